#pragma once
// Pose-dependent regenerative stability of a robot milling case (docs/stability.md). At a pose of
// the case (its initial one, or set points sampled along its path) the whole closed loop is
// linearized: the generated model's M, C, K (springs and the motors' back-EMF included), the
// actuators through the generated df/du, and the PID joint controllers as a linear system
// (integrator and derivative-filter states, optionally the hold's half-sample delay). The set point
// is held: the inverse kinematics and the gravity compensation only choose the linearization point,
// they are outside the loop (they see the trajectory, not the measured state). The result is a
// first-order system y' = A y + B F, X = C y from the cutting force F in the cutting plane to the
// tool point's displacement X in that plane, in the axes of milling::StabilityProblem, for the
// n-state semi- and full discretization of milling/lobes.hpp.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/model.hpp"
#include "machining/robot_machining.hpp"
#include "milling/lobes.hpp"

namespace robomill::machining {

// How the discrete PID (sampled at h = 1/sample_rate, output held) enters the continuous loop.
enum class ControllerModel {
  continuous,  // the PID law as written: kp + ki/s + kd s/(Tf s + 1), Tf = 1/(2 pi f_c)
  sampled,     // the same with the discrete filter's pole (Tf = -h/ln(Tf/(Tf+h))) and the hold's
               // delay h/2 as a first-order Pade approximant (one state per joint)
  none,        // the controller removed: the actuator inputs held at their static values
};
ControllerModel parse_controller_model(const std::string& name);  // UserError for an unknown name
const char* controller_model_name(ControllerModel m);

// The closed loop linearized at one pose.
struct ClosedLoop {
  Eigen::MatrixXd A;        // d x d, state [dq; dqd; integrals; filter states; hold states]
  Eigen::MatrixXd B_force;  // d x 3: ground-axis force at the tool point (N)
  Eigen::MatrixXd C_point;  // 3 x d: ground-axis displacement of the tool point (m)
  int coordinates = 0;      // n: dq and dqd are the first 2n states
  Eigen::VectorXd q;        // the configuration linearized about
  Eigen::VectorXd u;        // the inputs there (actuators holding the static load)
};

struct LoopSettings {
  ControllerModel controller = ControllerModel::continuous;
};

// One pose of the case for the lobes.
struct StabilityPose {
  double time = 0;                       // s along the case's set point
  Eigen::Vector3d setpoint = Eigen::Vector3d::Zero();  // tool point set point, ground, m
  Eigen::VectorXd joint_setpoint;        // the inverse kinematics' joint values
  Eigen::Vector2d feed = Eigen::Vector2d::UnitX();     // feed direction, workpiece plane (unit)
  bool cutting = false;                  // some of the tool's width meets the workpiece ahead
  double phi_start = 0, phi_exit = 0;    // immersion (milling::StabilityProblem), rad
  Eigen::Matrix<double, 2, 3> plane;     // rows: the problem's x (feed) and y axes in ground axes
  ClosedLoop loop;
  milling::StabilityProblem problem;     // teeth, Kt, Kn, immersion and `system`
  int dropped_states = 0;                // states neither the force reaches nor the displacement sees
  double dropped_growth = 0;             // their largest growing eigenvalue's real part, 1/s (-inf: none grows)
};

// The parts of a machining case the lobes need, checked: a [milling] table and a tool without helix,
// runout or uneven pitch. UserError FILE:LINE otherwise. Without a [controller] the model must hold
// itself (springs) and feed itself (its tool frame moving with time, as a machine's carriage).
void check_stability_case(const MachiningSpec& spec);

// Poses: `count` = 0 gives the case's initial pose; count >= 1 samples the set point at count times
// evenly from the motion's start to its end (the case's duration for an unbounded line).
// Drops from s the states the cutting force cannot reach or the tool displacement cannot see (a
// planar robot's out-of-plane modes, undamped ones among them, which would sit at |mu| = 1 whatever
// the depth): they take no part in the regenerative loop. Returns how many; `dropped_growth` gets
// the real part of the fastest of them that grows (damping ratio below -1e-8), -inf if none does.
int reduce_to_cut(milling::LinearCuttingSystem& s, double* dropped_growth = nullptr);

std::vector<StabilityPose> stability_poses(const MachiningSpec& spec, const CaseSpec& case_spec,
                                           const Model& model, int count, const LoopSettings& settings);

// The closed loop at time t with the controller's joints at their values in `q` (the set point):
// the feedback coordinates at rest there (with gravity compensation: at its static pose), the
// other coordinates and the actuator inputs from the statics f(q, 0, u) = 0 (the integral actions
// make that the loop's rest state). `controller` may be null (the open robot at q, inputs zero).
ClosedLoop linearize_closed_loop(const Model& model, const control::JointControllerSettings* controller,
                                 const Eigen::VectorXd& q, int tool_frame, std::array<int, 3> force_inputs,
                                 const LoopSettings& settings, double t = 0);

// Immersion of a straight cut at tool centre `centre` (workpiece plane, m) moving along `feed`
// (unit) over the polygon `workpiece`: the band of lateral offsets s in [-R, R] along `lateral`
// whose line along the feed meets the workpiece. False when none does.
bool engaged_band(const std::vector<Eigen::Vector2d>& workpiece, const Eigen::Vector2d& centre,
                  const Eigen::Vector2d& feed, const Eigen::Vector2d& lateral, double radius, double& s_low,
                  double& s_high);

// Spindle and tool modes in series at the tool point ([milling.tool_modes], ground axes): their
// states appended to the loop's, driven by the same tool-point force, their deflection added to the
// tool point's (the receptances add: H_tip = H_robot + H_tool).
void add_series_modes(ClosedLoop& loop, const milling::ModalDynamics& modes);

// The cutting system in the problem's axes (rows of `plane`: its x and y in ground axes): the force
// F_p enters as plane^T F_p, the displacement is plane X.
milling::LinearCuttingSystem cutting_system(const ClosedLoop& loop, const Eigen::Matrix<double, 2, 3>& plane);

}  // namespace robomill::machining
