#pragma once
// Fixed-step generalized-alpha integrator (Chung & Hulbert 1993) for M(q,t) qdd = f(q, qd, t, u),
// with a Newton iteration on the accelerations that uses the generated Jacobians. rho_infinity = 1
// is the undamped trapezoidal rule (Newmark beta = 1/4, gamma = 1/2, as in EasyDyn); lower values
// damp the spurious high frequencies of stiff flexible links.
#include <Eigen/Dense>
#include <stdexcept>
#include <string>

#include "core/model.hpp"
#include "integrators/inputs.hpp"

namespace robomill {

struct GeneralizedAlphaSettings {
  double step = 1e-3;          // s
  double rho_infinity = 1.0;   // spectral radius at infinite frequency, in [0, 1]
  int max_iterations = 30;     // Newton iterations per step
  double tolerance = 1e-10;    // on the residual, relative to the size of M qdd and f
  // Re-evaluate the Jacobians every n iterations (1: full Newton). 0: keep the iteration matrix
  // across steps while an iteration divides the residual by at least 1 / kept_contraction
  // (modified Newton); a step that does not converge is redone with a fresh matrix. Same
  // solution, far fewer Jacobians.
  int jacobian_refresh = 1;
  // A kept matrix drifts from the true one as the state moves: on the paper's flexible milling
  // case an iteration divides the residual by 6e4 just after a refresh, by 50 after 2.5 s. Past
  // 1e-3 most steps need a third evaluation of M and f; renewing the matrix then costs one
  // Jacobian (about 90 evaluations of M and f on that robot) every 190 steps instead.
  double kept_contraction = 1e-3;
  // A step whose Newton iteration fails, with a fresh matrix too, is redone as sub-steps of half
  // its length, halved again while one fails, down to 1 / 2^max_halvings of it; the sub-steps end
  // exactly where the step would have (an output row, a controller sample). Only a failure at the
  // smallest sub-step stops the run. 0: no sub-steps.
  int max_halvings = 6;
};

// Raised when a step fails: Newton does not converge, or the state becomes NaN/Inf.
class IntegrationFailure : public std::runtime_error {
 public:
  IntegrationFailure(const std::string& what, double t) : std::runtime_error(what), time(t) {}
  double time;
};

class GeneralizedAlpha {
 public:
  GeneralizedAlpha(const Model& model, const GeneralizedAlphaSettings& settings);

  // Sets the state at t0; the accelerations come from M qdd = f. `inputs` may be null; `u` holds the
  // inputs that no provider sets and is kept for the whole run.
  void initialize(double t0, const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0,
                  const Eigen::VectorXd& u, InputProvider* inputs);

  // One step of `settings.step` (or shorter, to end on `t_end`). Throws IntegrationFailure.
  void step(double t_end = 1e300);

  double time() const { return t_; }
  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& qd() const { return qd_; }
  const Eigen::VectorXd& qdd() const { return qdd_; }
  // inputs used in the last accepted step
  const Eigen::VectorXd& inputs() const { return u_trial_; }
  long steps() const { return steps_; }
  long iterations() const { return iterations_; }
  long jacobian_evaluations() const { return jacobian_evaluations_; }
  // Steps that were completed by sub-steps after a Newton failure, and those sub-steps (each
  // also counted in steps()).
  long recovered_steps() const { return recovered_steps_; }
  long substeps() const { return substeps_; }
  const GeneralizedAlphaSettings& settings() const { return settings_; }

 private:
  // qdd = acc = M^-1 f at the current state with the providers' inputs (a start, or a restart
  // after inputs that jump)
  void start_accelerations();
  // Newton iteration for a step of h from the current state into the *_new_ vectors; false when it
  // does not converge (or the state is not finite). Leaves the current state alone.
  bool solve_step(double h);
  // Makes the *_new_ vectors the current state at t_new and tells the providers.
  void commit(double t_new);
  std::string failure_text(double t_new) const;

  const Model& model_;
  Data data_;
  GeneralizedAlphaSettings settings_;
  InputProvider* provider_ = nullptr;
  double alpha_m_, alpha_f_, beta_, gamma_;
  double t_ = 0;
  long steps_ = 0, iterations_ = 0, jacobian_evaluations_ = 0, recovered_steps_ = 0, substeps_ = 0;
  int last_iterations_ = 0;
  bool matrix_valid_ = false;  // iteration_matrix_ / lu_ hold a factorization for matrix_step_
  double matrix_step_ = 0;
  Eigen::VectorXd q_, qd_, qdd_, acc_;  // acc_: the algorithmic acceleration "a"
  Eigen::VectorXd u_, u_trial_;
  // workspace of a step
  Eigen::VectorXd q_new_, qd_new_, qdd_new_, acc_new_, residual_, delta_;
  Eigen::MatrixXd iteration_matrix_, du_dq_, du_dqd_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  Eigen::LDLT<Eigen::MatrixXd> mass_ldlt_;
};

}  // namespace robomill
