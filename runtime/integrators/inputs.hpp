#pragma once
// Inputs of a model (motor voltages, cutting forces, ...) come from providers. A provider is
// evaluated at trial states inside the integrator's iterations and must not change anything
// there; it is told once per accepted step, which is where a workpiece surface is updated or a
// discrete controller samples.
#include <Eigen/Dense>
#include <vector>

namespace robomill {

class InputProvider {
 public:
  virtual ~InputProvider() = default;
  // Writes the inputs this provider owns into u (leaves the others alone). No side effects.
  virtual void evaluate(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                        Eigen::VectorXd& u) = 0;
  // Optional: d(u)/d(q) and d(u)/d(qd) of the inputs it owns (nu x nq, column-major), added to the
  // integrator's iteration matrix. Returns false when it does not provide them.
  virtual bool input_jacobians(double /*t*/, const Eigen::VectorXd& /*q*/,
                               const Eigen::VectorXd& /*qd*/, Eigen::MatrixXd& /*du_dq*/,
                               Eigen::MatrixXd& /*du_dqd*/) {
    return false;
  }
  // Called after each accepted step with the accepted state.
  virtual void accept(double /*t*/, const Eigen::VectorXd& /*q*/, const Eigen::VectorXd& /*qd*/) {}
  // The time of the next event this provider needs a step to end on (controller sample), or +inf.
  virtual double next_event_time(double /*t*/) const { return 1e300; }
};

// Several providers in a fixed order; later ones overwrite earlier ones' entries.
class InputStack : public InputProvider {
 public:
  void add(InputProvider* provider) { providers_.push_back(provider); }
  void evaluate(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                Eigen::VectorXd& u) override {
    for (auto* p : providers_) p->evaluate(t, q, qd, u);
  }
  void accept(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) override {
    for (auto* p : providers_) p->accept(t, q, qd);
  }
  double next_event_time(double t) const override {
    double next = 1e300;
    for (auto* p : providers_) next = std::min(next, p->next_event_time(t));
    return next;
  }
  bool empty() const { return providers_.empty(); }

 private:
  std::vector<InputProvider*> providers_;
};

}  // namespace robomill
