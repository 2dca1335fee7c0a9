#include "control/force_control.hpp"

#include <cmath>

#include "core/error.hpp"

namespace robomill::control {

ForceSensor::ForceSensor(double filter_hz, const Eigen::Vector3d* source) : source_(source) {
  if (!(filter_hz > 0) || !std::isfinite(filter_hz)) throw UserError("force sensor: filter_hz must be positive (Hz)");
  tau_ = 1 / (2 * M_PI * filter_hz);
}

void ForceSensor::start(double t) {
  last_t_ = t;
  last_ = source_ ? *source_ : Eigen::Vector3d::Zero();
  stage_ = filtered_ = integral_ = reading_ = ahead_ = Eigen::Vector3d::Zero();  // a zeroed sensor: a force present at t0 is a step
  window_ = 0;
  samples_ = 0;
}

const Eigen::Vector3d& ForceSensor::sample() {
  const Eigen::Vector3d previous = reading_;
  const double h = window_;
  if (window_ > 0) reading_ = integral_ / window_;
  else reading_ = filtered_;  // no step since the last sample
  if (samples_ > 0 && h > 0) ahead_ = reading_ + (2 * tau_ + h) / h * (reading_ - previous);
  else ahead_ = reading_;
  ++samples_;
  integral_.setZero();
  window_ = 0;
  return reading_;
}

void ForceSensor::accept(double t, const Eigen::VectorXd&, const Eigen::VectorXd&) {
  const double dt = t - last_t_;
  const Eigen::Vector3d now = source_ ? *source_ : Eigen::Vector3d::Zero();
  if (dt > 0) {
    const double a = std::exp(-dt / tau_), c = tau_ * (1 - a) / dt;  // c -> 1 as dt -> 0
    const Eigen::Vector3d stage = a * stage_ + (c - a) * last_ + (1 - c) * now;
    const Eigen::Vector3d filtered = a * filtered_ + (c - a) * stage_ + (1 - c) * stage;
    integral_ += 0.5 * dt * (filtered_ + filtered);
    window_ += dt;
    filtered_ = filtered;
    stage_ = stage;
  }
  last_ = now;
  last_t_ = t;
}

ForceCompensation::ForceCompensation(const Model& model, int frame, std::vector<int> joints,
                                     std::vector<int> actuators, const Eigen::VectorXd& rest)
    : model_(model), data_(model), frame_(frame), joints_(joints), hold_(model, joints, std::move(actuators), rest) {
  const int n = int(joints_.size());
  qj_.resize(n);
  with_.resize(n);
  without_.resize(n);
  torques_ = Eigen::VectorXd::Zero(n);
  load_ = zero_ = Eigen::VectorXd::Zero(model.nq);
}

bool ForceCompensation::solve(double t, const Eigen::VectorXd& q, const Eigen::Vector3d& force, double gain,
                              Eigen::VectorXd& inputs) {
  compute_outputs(model_, data_, t, q, zero_);
  // the tool force's generalized forces: the translational rows of the tool frame's Jacobian
  load_.noalias() = data_.output_jacobian.block(0, frame_ * model_.nq, 3, model_.nq).transpose() * (gain * force);
  for (size_t i = 0; i < joints_.size(); ++i) {
    qj_[i] = q[joints_[i]];
    torques_[i] = load_[joints_[i]];
  }
  if (!hold_.solve(t, qj_, without_, &zero_)) return false;
  if (!hold_.solve(t, qj_, with_, &load_)) return false;
  inputs = with_ - without_;
  return true;
}

double force_loop_update(const ForceLoopSettings& s, ForceLoopState& state, const Eigen::Vector3d& force, double h) {
  state.measured = s.direction.dot(force);
  state.error = s.setpoint - state.measured;
  state.integral += s.ki * h * state.error;
  state.shift = s.kp * state.error + state.integral;
  return state.shift;
}

}  // namespace robomill::control
