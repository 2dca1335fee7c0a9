#pragma once
// Variable-step BDF (SUNDIALS CVODE) on the first-order form y = [q, qd], with the generated
// Jacobians assembled into the dense Jacobian of the right-hand side.
#include <Eigen/Dense>

#include "core/model.hpp"
#include "integrators/inputs.hpp"

namespace robomill {

struct CvodeSettings {
  double relative_tolerance = 1e-8;
  double absolute_tolerance = 1e-10;
  long max_steps = 1000000;  // per call of advance()
};

class Cvode {
 public:
  Cvode(const Model& model, const CvodeSettings& settings);
  ~Cvode();
  Cvode(const Cvode&) = delete;
  Cvode& operator=(const Cvode&) = delete;

  void initialize(double t0, const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0, const Eigen::VectorXd& u,
                  InputProvider* inputs);
  // Integrates to exactly t_out (a stop time, no interpolation). Throws IntegrationFailure.
  void advance(double t_out);

  double time() const { return t_; }
  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& qd() const { return qd_; }
  const Eigen::VectorXd& inputs() const { return u_trial_; }
  long steps() const;

  // used by the C callbacks
  int right_hand_side(double t, const double* y, double* ydot);
  int jacobian(double t, const double* y, double* J);

 private:
  const Model& model_;
  Data data_;
  CvodeSettings settings_;
  InputProvider* provider_ = nullptr;
  void* context_ = nullptr;  // SUNContext
  void* memory_ = nullptr;
  void* y_ = nullptr;        // N_Vector
  void* matrix_ = nullptr;   // SUNMatrix
  void* solver_ = nullptr;   // SUNLinearSolver
  double t_ = 0;
  Eigen::VectorXd q_, qd_, u_, u_trial_, qt_, qdt_, qdd_, scratch_;
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
};

}  // namespace robomill
