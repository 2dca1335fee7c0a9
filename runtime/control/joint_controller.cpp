#include "control/joint_controller.hpp"

#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "integrators/generalized_alpha.hpp"

namespace robomill::control {

JointController::JointController(const Model& model, const JointControllerSettings& settings)
    : s_(settings) {
  if (!(s_.sample_rate > 0)) throw UserError("controller sample rate must be positive (Hz)");
  if (s_.start_time < 0) throw UserError("controller start time must not be negative (s)");
  const size_t n = s_.joints.size();
  if (n == 0 || s_.inputs.size() != n || s_.gains.size() != n)
    throw UserError("controller: joints, actuators and gains must have the same length");
  if (s_.feedback.empty()) s_.feedback = s_.joints;
  if (s_.feedback.size() != n) throw UserError("controller: one feedback coordinate per joint");
  if (s_.ik == IkMethod::planar3r && n != 3)
    throw UserError("controller: the planar3r inverse kinematics needs exactly 3 joints");
  state_.assign(n, PidState{});
  output_ = feedforward_ = Eigen::VectorXd::Zero(n);
  setpoint_.resize(n);
  candidate_.resize(n);
  if (s_.initial_q.size() == 0) s_.initial_q = model.initial_q;
  if (s_.initial_q.size() != model.nq) throw UserError("controller: the initial coordinates have the wrong size");
  for (size_t i = 0; i < n; ++i) setpoint_[i] = s_.initial_q[s_.joints[i]];
  feedback_setpoint_ = setpoint_;
  if (s_.ik == IkMethod::numerical) {
    s_.numerical.joints = s_.joints;
    s_.numerical.rest = s_.initial_q;
    ik_ = std::make_unique<NumericalIk>(model, s_.numerical);
  }
  if (s_.gravity_compensation)
    gravity_ = std::make_unique<GravityCompensation>(model, s_.joints, s_.inputs, s_.initial_q);
  if (s_.hold.size() != 0) {
    if (s_.hold.size() != int(n)) throw UserError("controller: one holding input per joint");
    output_ = s_.hold;
    if (!gravity_)
      for (size_t i = 0; i < n; ++i) {
        // (a loop without an integrator holds a load only with a steady error)
        if (s_.gains[i].ki == 0 && std::abs(s_.hold[i]) > 1e-12 * s_.hold.cwiseAbs().maxCoeff())
          throw UserError("the equilibrium's holding input of joint " + std::to_string(i) +
                          " needs gravity_compensation = true or an integral gain 'ki' on that joint");
        state_[i].integral = s_.hold[i];
      }
  }
  motion_feedforward_ = rate_ = acceleration_ = Eigen::VectorXd::Zero(n);
  half_ = full_ = setpoint_;
  reference_ = s_.initial_q;
  if (s_.feedforward != FeedforwardKind::none)
    ff_ = std::make_unique<InputFeedforward>(model, s_.feedforward, s_.joints, s_.feedback, s_.inputs, s_.initial_q);
  compensation_out_ = Eigen::VectorXd::Zero(n);
  const bool predicted = s_.deflection_compensation && s_.deflection_force == DeflectionForce::predicted;
  if (s_.force_compensation || s_.force_loop || (s_.deflection_compensation && !predicted)) {
    if (!(s_.force_filter_hz > 0)) throw UserError("controller: force control needs the force sensor's filter_hz (Hz)");
    sensor_ = std::make_unique<ForceSensor>(s_.force_filter_hz, nullptr);
  }
  if (s_.force_compensation) {
    if (s_.force_frame < 0 || s_.force_frame >= model.nout) throw UserError("controller: force compensation needs the tool frame");
    compensation_ = std::make_unique<ForceCompensation>(model, s_.force_frame, s_.joints, s_.inputs, s_.initial_q);
  }
  if (s_.deflection_compensation) {
    if (s_.force_frame < 0 || s_.force_frame >= model.nout) throw UserError("controller: deflection compensation needs the tool frame");
    deflection_ = std::make_unique<DeflectionCompensation>(model, s_.force_frame, s_.feedback, s_.initial_q);
    deflection_pose_ = s_.initial_q;
    if (predicted) {
      if (!s_.prediction) throw UserError("controller: the predicted force's deflection compensation needs the cut ([milling])");
      predicted_ = std::make_unique<PredictedCuttingForce>(*s_.prediction, s_.trajectory);
    }
  }
  if (s_.force_loop) {
    const double norm = s_.force_loop->direction.norm();
    if (!(norm > 0) || !std::isfinite(norm)) throw UserError("controller: the force direction must be a non-zero vector");
    s_.force_loop->direction /= norm;
  }
}

double JointController::next_event_time(double) const {
  return s_.start_time + double(samples_) / s_.sample_rate;
}

void JointController::evaluate(double, const Eigen::VectorXd&, const Eigen::VectorXd&,
                               Eigen::VectorXd& u) {
  for (size_t i = 0; i < s_.inputs.size(); ++i) u[s_.inputs[i]] = output_[i];
}

void JointController::solve_ik(double t, const Eigen::VectorXd& q, Eigen::VectorXd& joints) {
  Eigen::Vector3d p = s_.trajectory.position(t);
  if (s_.force_loop) p += loop_state_.shift * s_.force_loop->direction;  // the admittance's shift
  // where the tool must be commanded so that it deflects onto the path: the predicted force is
  // known ahead, so its shift moves over the hold (and the feedforward sees that motion)
  if (predicted_ && t != sample_time_) p -= deflection_->compliance() * predicted_->force(t);
  else p -= deflection_shift_;
  const Eigen::Matrix3d& R = s_.trajectory.rotation;
  auto stop = [&](const char* what, double residual) {
    char text[160];
    std::snprintf(text, sizeof text, "at t = %.9g s the controller's set point is %s (residual %.3g m); set point: ",
                  t, what, residual);
    throw IntegrationFailure(text + NumericalIk::describe(p, R), t);
  };
  if (s_.ik == IkMethod::planar3r) {
    Eigen::Vector3d qd;
    const double phi = s_.planar_angle;
    if (!inverse_kinematics(s_.arm, p.x(), p.y(), phi, s_.elbow, qd)) {
      const double r = std::hypot(p.x() - s_.arm.L3 * std::cos(phi), p.y() - s_.arm.L3 * std::sin(phi));
      stop("out of reach of the planar 3R arm", std::max(r - (s_.arm.L1 + s_.arm.L2), std::abs(s_.arm.L1 - s_.arm.L2) - r));
    }
    for (int i = 0; i < 3; ++i) {  // the branch of each angle nearest the measured one
      const double qi = q[s_.joints[i]];
      joints[i] = qd[i] + 2 * M_PI * std::round((qi - qd[i]) / (2 * M_PI));
    }
  } else {
    candidate_ = joints;  // warm start: the last solution
    switch (ik_->solve(t, p, R, candidate_)) {
      case IkStatus::converged: break;
      case IkStatus::unreachable: stop("unreachable", ik_->residual());
      case IkStatus::singular: {
        char what[100];
        std::snprintf(what, sizeof what, "at a singular pose (smallest singular value %.3g m)", ik_->smallest_singular_value());
        stop(what, ik_->residual());
      }
      case IkStatus::not_converged: {
        char what[100];
        std::snprintf(what, sizeof what, "not found: the inverse kinematics did not converge in %d iterations", ik_->iterations());
        stop(what, ik_->residual());
      }
    }
    joints = candidate_;
  }
}

void JointController::solve_setpoint(double t, const Eigen::VectorXd& q) {
  solve_ik(t, q, setpoint_);
  auto stop = [&](const char* what, double residual) {
    char text[160];
    std::snprintf(text, sizeof text, "at t = %.9g s the controller's set point is %s (residual %.3g); set point: ",
                  t, what, residual);
    Eigen::Vector3d p = s_.trajectory.position(t);
    if (s_.force_loop) p += loop_state_.shift * s_.force_loop->direction;
    throw IntegrationFailure(text + NumericalIk::describe(p, s_.trajectory.rotation), t);
  };
  feedback_setpoint_ = setpoint_;
  if (gravity_) {
    if (!gravity_->solve(t, setpoint_, feedforward_)) stop("not holdable: the gravity compensation did not converge", gravity_->residual());
    for (size_t i = 0; i < s_.feedback.size(); ++i) feedback_setpoint_[i] = gravity_->static_pose()[s_.feedback[i]];
  }
}

void JointController::start(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  if (samples_ == 0 && std::abs(t - s_.start_time) <= 1e-9 / s_.sample_rate) accept(t, q, qd);
}

void JointController::accept(double t, const Eigen::VectorXd& q, const Eigen::VectorXd&) {
  const double due = next_event_time(t);
  if (t < due - 1e-9 / s_.sample_rate) return;
  const double h = 1 / s_.sample_rate;
  if (sensor_) sensor_->sample();  // the filtered force's mean over the last sample period
  if (s_.force_loop && t >= s_.force_loop->start_time - 1e-9 / s_.sample_rate) {
    const double shift = force_loop_update(*s_.force_loop, loop_state_, sensor_->reading(), h);
    if (!(std::abs(shift) <= s_.force_loop->max_shift)) {
      char text[300];
      std::snprintf(text, sizeof text,
                    "at t = %.9g s the force loop's set-point shift is %.4g m, beyond max_shift = %.4g m (force %.4g N "
                    "against the set point %.4g N): the force gains make the loop unstable, or the set point cannot be reached",
                    t, shift, s_.force_loop->max_shift, loop_state_.measured, s_.force_loop->setpoint);
      throw IntegrationFailure(text, t);
    }
  }
  if (deflection_) {
    // the compliance at the last set point's static pose; the sensed force carried to mid-hold,
    // or the predicted one at the sample time (and, in solve_ik, over the hold)
    deflection_pose_ = gravity_ ? gravity_->static_pose() : s_.initial_q;
    for (size_t i = 0; i < s_.joints.size(); ++i) deflection_pose_[s_.joints[i]] = setpoint_[i];
    sample_time_ = t;
    const Eigen::Vector3d force = predicted_ ? predicted_->force(t) : sensor_->ahead();
    if (!deflection_->deflection(t, deflection_pose_, force, deflection_shift_)) {
      char text[160];
      std::snprintf(text, sizeof text, "at t = %.9g s the deflection compensation's stiffness is singular", t);
      throw IntegrationFailure(text, t);
    }
  }
  solve_setpoint(t, q);
  if (ff_) {
    // the set point's motion over the coming hold (zero-order hold: its mean rate and its
    // acceleration at mid-hold, from the set points at t, t + h/2 and t + h)
    half_ = setpoint_;
    solve_ik(t + 0.5 * h, q, half_);
    full_ = half_;
    solve_ik(t + h, q, full_);
    rate_ = (full_ - setpoint_) / h;
    acceleration_ = 4 * (full_ - 2 * half_ + setpoint_) / (h * h);
    reference_ = gravity_ ? gravity_->static_pose() : s_.initial_q;
    for (size_t i = 0; i < s_.joints.size(); ++i) reference_[s_.joints[i]] = half_[i];
    if (!ff_->compute(t + 0.5 * h, reference_, rate_, acceleration_, motion_feedforward_)) {
      char text[160];
      std::snprintf(text, sizeof text, "at t = %.9g s the feedforward's actuators do not move the joints (a singular pose)", t);
      throw IntegrationFailure(text, t);
    }
  }
  const bool gravity_in_feedforward = ff_ && ff_->includes_gravity();
  for (size_t i = 0; i < s_.joints.size(); ++i)
    output_[i] = pid_update(s_.gains[i], state_[i], feedback_setpoint_[i] - q[s_.feedback[i]], h) +
                 (gravity_in_feedforward ? 0.0 : feedforward_[i]) + motion_feedforward_[i];
  if (compensation_) {
    if (!compensation_->solve(t, q, sensor_->ahead(), s_.force_compensation->gain, compensation_out_)) {
      char text[200];
      std::snprintf(text, sizeof text, "at t = %.9g s the force compensation did not converge (residual %.3g)", t,
                    compensation_->residual());
      throw IntegrationFailure(text, t);
    }
    output_ += compensation_out_;
  }
  ++samples_;
}

}  // namespace robomill::control
