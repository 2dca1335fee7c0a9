#include "control/feedforward.hpp"

#include <cmath>

#include "core/error.hpp"

namespace robomill::control {

bool parse_feedforward(const std::string& text, FeedforwardKind& kind) {
  if (text == "none") kind = FeedforwardKind::none;
  else if (text == "velocity") kind = FeedforwardKind::velocity;
  else if (text == "acceleration") kind = FeedforwardKind::acceleration;
  else if (text == "inverse_dynamics") kind = FeedforwardKind::inverse_dynamics;
  else return false;
  return true;
}

InputFeedforward::InputFeedforward(const Model& model, FeedforwardKind kind, const std::vector<int>& joints,
                                   const std::vector<int>& feedback, const std::vector<int>& actuators,
                                   const Eigen::VectorXd& rest)
    : model_(model), data_(model), kind_(kind), actuators_(actuators) {
  const int n = int(joints.size());
  if (int(actuators.size()) != n || (!feedback.empty() && int(feedback.size()) != n))
    throw UserError("feedforward: one actuator and one feedback coordinate per joint");
  P_ = Eigen::MatrixXd::Zero(model.nq, n);
  for (int i = 0; i < n; ++i) {
    P_(joints[i], i) = 1;
    if (!feedback.empty() && feedback[i] != joints[i]) P_(feedback[i], i) = 1;
  }
  B_.resize(n, n);
  qd_ = qdd_ = zero_ = Eigen::VectorXd::Zero(model.nq);
  u_ = Eigen::VectorXd::Zero(model.nu);
  rhs_ = du_ = Eigen::VectorXd::Zero(n);
  lu_ = Eigen::PartialPivLU<Eigen::MatrixXd>(n);
  Eigen::VectorXd out(n);
  if (!compute(0, rest, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), out))
    throw UserError("feedforward: the actuators do not move the joints at the initial pose (P^T df/du is singular)");
}

bool InputFeedforward::compute(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd_j,
                               const Eigen::VectorXd& qdd_j, Eigen::VectorXd& inputs) {
  const int n = int(actuators_.size());
  qd_.noalias() = P_ * qd_j;
  qdd_.noalias() = P_ * qdd_j;
  u_.setZero();
  const bool full = kind_ == FeedforwardKind::inverse_dynamics;
  // df/du and df/dqd at rest (velocity, acceleration) or at the set point's rates (inverse dynamics)
  compute_dynamics_and_jacobians(model_, data_, t, q, full ? qd_ : zero_, zero_, u_);
  for (int i = 0; i < n; ++i) B_.col(i).noalias() = P_.transpose() * data_.dforces_du.col(actuators_[i]);
  lu_.compute(B_);
  const auto pivots = lu_.matrixLU().diagonal().cwiseAbs();
  if (!(pivots.minCoeff() > 1e-14 * pivots.maxCoeff())) return false;
  if (!full) {
    rhs_.noalias() = -P_.transpose() * (data_.dforces_dqd * qd_);
    if (kind_ == FeedforwardKind::acceleration) rhs_.noalias() += P_.transpose() * (data_.mass_matrix * qdd_);
    inputs.noalias() = lu_.solve(rhs_);
    return inputs.allFinite();
  }
  // P^T (M qdd - f(q, qd, u)) = 0; f is affine in a DC motor's voltage (one step), Newton otherwise
  inputs.setZero();
  for (int iteration = 0; iteration < 5; ++iteration) {
    rhs_.noalias() = P_.transpose() * (data_.mass_matrix * qdd_ - data_.forces);
    du_.noalias() = lu_.solve(rhs_);
    inputs += du_;
    if (!inputs.allFinite()) return false;
    if (du_.cwiseAbs().maxCoeff() <= 1e-12 * std::max(1.0, inputs.cwiseAbs().maxCoeff())) return true;
    for (int i = 0; i < n; ++i) u_[actuators_[i]] = inputs[i];
    compute_dynamics(model_, data_, t, q, qd_, u_);
  }
  return true;  // (an input law nonlinear beyond five Newton steps: the last iterate)
}

}  // namespace robomill::control
