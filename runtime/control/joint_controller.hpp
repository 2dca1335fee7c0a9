#pragma once
// The seed's two-level controller (Section II.C, Fig. 10) for any number of joints, as an input
// provider: at each sample (a fixed rate from `start_time`) the trajectory's pose goes through the
// inverse kinematics (numerical on the model's tool frame, or the planar 3R closed form) to joint
// set points, each joint's PID turns its error into an actuator input, held until the next
// sample; with gravity compensation the inputs that hold the robot at the set point are added, with
// feedforward the inputs that move the model along the set point (control/feedforward.hpp).
// Samples happen on accepted steps only (the integrator ends a step on every sample time), never
// inside a trial evaluation. With a force sensor (control/force_control.hpp) the filtered tool force
// can be compensated (Jᵀ F through the actuators' law, added to the PID outputs) and held at a set
// point along one direction (the admittance shifts the set point before the inverse kinematics). A set point the IK cannot reach stops the run (IntegrationFailure
// with the time, the set point and the residual). Nothing allocates per sample.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/deflection_compensation.hpp"
#include "control/feedforward.hpp"
#include "control/force_control.hpp"
#include "control/gravity_compensation.hpp"
#include "control/inverse_kinematics.hpp"
#include "control/numerical_ik.hpp"
#include "control/pid.hpp"
#include "control/predicted_force.hpp"
#include "control/trajectory.hpp"
#include "core/model.hpp"
#include "integrators/inputs.hpp"

namespace robomill::control {

enum class IkMethod { numerical, planar3r };
// The force deflection_compensation shifts the set point against.
enum class DeflectionForce { sensed, predicted };

struct JointControllerSettings {
  std::vector<int> joints;    // coordinates the inverse kinematics sets
  std::vector<int> feedback;  // coordinates each PID measures (empty: the joints themselves)
  std::vector<int> inputs;    // actuator input of each joint
  std::vector<PidGains> gains;
  IkMethod ik = IkMethod::numerical;
  Planar3R arm;               // planar3r: link lengths
  int elbow = 1;              // planar3r: sign of sin(q1)
  double planar_angle = 0;    // planar3r: the held angle of the last link, rad
  NumericalIkSettings numerical;  // numerical: frame, task, tolerances (joints and rest are filled in)
  bool gravity_compensation = false;
  double sample_rate = 100;   // Hz
  double start_time = 0.05;   // s, first sample; the inputs are 0 before
  LineTrajectory trajectory;
  Eigen::VectorXd initial_q;  // the run's initial coordinates (empty: the model's): warm start, rest pose
  // Per joint, the inputs that hold the initial static pose ([initial] equilibrium = true; empty:
  // none): the outputs before the first sample (the drives hold the arm from t = 0) and, without
  // gravity compensation, the integrators' start, so the first samples hold it too.
  Eigen::VectorXd hold;
  // Input feedforward from the set point's motion (control/feedforward.hpp)
  FeedforwardKind feedforward = FeedforwardKind::none;
  // The set point shifted against the tool's static deflection under the sensed force (needs the
  // force sensor and force_frame) or the force predicted from the programmed engagement
  // (control/deflection_compensation.hpp, control/predicted_force.hpp; needs `prediction`)
  bool deflection_compensation = false;
  DeflectionForce deflection_force = DeflectionForce::sensed;
  std::optional<CutPrediction> prediction;
  // Force-aware control: the sensor's cut-off (0: no sensor), compensation and the force loop; the
  // Jacobian is the one of output frame `force_frame` (the tool frame).
  double force_filter_hz = 0;
  int force_frame = -1;
  std::optional<ForceCompensationSettings> force_compensation;
  std::optional<ForceLoopSettings> force_loop;
};

class JointController : public InputProvider {
 public:
  JointController(const Model& model, const JointControllerSettings& settings);
  void evaluate(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                Eigen::VectorXd& u) override;
  void accept(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) override;
  double next_event_time(double t) const override;

  int joints() const { return int(s_.joints.size()); }
  const Eigen::VectorXd& outputs() const { return output_; }          // actuator inputs held
  const Eigen::VectorXd& joint_setpoint() const { return setpoint_; }  // joint set points
  const Eigen::VectorXd& feedforward() const { return feedforward_; }  // gravity compensation part
  const Eigen::VectorXd& motion_feedforward() const { return motion_feedforward_; }  // [controller] feedforward part
  const Eigen::VectorXd& joint_rate_setpoint() const { return rate_; }  // over the coming hold (feedforward only)
  const Eigen::Vector3d& deflection_shift() const { return deflection_shift_; }  // m, taken off the set point
  const PredictedCuttingForce* predicted_force() const { return predicted_.get(); }  // null unless predicted
  const JointControllerSettings& settings() const { return s_; }
  long samples() const { return samples_; }
  // The sample at the start time when it is the initial time (the integrator reports accepted
  // steps only, the first one a step later).
  void start(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd);
  NumericalIk* numerical_ik() { return ik_.get(); }
  // The force sensor (null without one): it goes into the input stack after the provider whose
  // accepted force it measures (set_force_source), so the controller samples the filtered force.
  ForceSensor* force_sensor() { return sensor_.get(); }
  void set_force_source(const Eigen::Vector3d* force, double t0) {
    if (!sensor_) return;
    sensor_->set_source(force);
    sensor_->start(t0);
  }
  const Eigen::VectorXd& force_compensation() const { return compensation_out_; }  // inputs added, per joint
  const ForceLoopState& force_loop_state() const { return loop_state_; }

 private:
  void solve_setpoint(double t, const Eigen::VectorXd& q);
  // The joints that put the tool frame on the trajectory at t (warm start and result in `joints`).
  void solve_ik(double t, const Eigen::VectorXd& q, Eigen::VectorXd& joints);
  std::unique_ptr<InputFeedforward> ff_;
  std::unique_ptr<DeflectionCompensation> deflection_;
  std::unique_ptr<PredictedCuttingForce> predicted_;
  Eigen::Vector3d deflection_shift_ = Eigen::Vector3d::Zero();  // at the sample time
  double sample_time_ = 0;
  Eigen::VectorXd deflection_pose_;
  Eigen::VectorXd half_, full_, rate_, acceleration_, reference_, motion_feedforward_;
  JointControllerSettings s_;
  std::unique_ptr<NumericalIk> ik_;
  std::unique_ptr<GravityCompensation> gravity_;
  std::unique_ptr<ForceSensor> sensor_;
  std::unique_ptr<ForceCompensation> compensation_;
  ForceLoopState loop_state_;
  Eigen::VectorXd compensation_out_;
  std::vector<PidState> state_;
  Eigen::VectorXd output_, setpoint_, feedback_setpoint_, feedforward_, candidate_;
  long samples_ = 0;
};

}  // namespace robomill::control
