#pragma once
// Force-aware control of a robot's tool (the seed's outlook, Section IV.A: "an hybrid position and
// force controller"), the parts the joint controller composes:
// - ForceSensor: the measured tool force through a second-order low-pass at filter_hz (two equal
//   first-order sections, critically damped: a strain-gauge sensor's anti-aliasing filter), advanced
//   on every accepted step with each section's first-order-hold solution, read by the controller at
//   its samples. Second order because the force of a one-tooth cutter is rich in harmonics: at
//   8000 rpm and 100 Hz sampling the third (400 Hz) is sampled at the same phase every time, and a
//   first-order filter at 10 Hz lets 1/40 of it through as a bias of the compensation. The
//   controller reads the filtered force's mean over its last sample period (an integrating
//   sensor): the readings' mean is then the force's mean whatever the harmonics, where a reading
//   of the filter at the sample instants keeps a bias of what the filter lets through of them
//   (about 1 % of the paper cut's force at 40 Hz). The force loop uses that mean; the
//   compensation the mean carried forward over its delay (ahead()), else it lags the force by
//   2 T + h while the force grows on entry.
// - ForceCompensation: the actuator inputs that cancel a tool force, Jᵀ F through the generated
//   tool-frame Jacobian, turned into inputs by the actuators' own law (the gravity compensation's
//   Newton on the generated f and df/du).
// - ForceLoop: a discrete admittance along one task direction n: the force error shifts the tool set
//   point along n, a PI on the error (docs/case-file.md gives the laws and their discrete forms).
// Nothing allocates per step or sample.
#include <Eigen/Dense>
#include <memory>
#include <vector>

#include "control/gravity_compensation.hpp"
#include "core/model.hpp"
#include "integrators/inputs.hpp"

namespace robomill::control {

// Each section: y' = (x - y) / T, T = 1 / (2 pi filter_hz) (the filter is 1/(T s + 1)^2). Over a
// step of length dt with x linear from x0 to x1: y1 = a y0 + b0 x0 + b1 x1, a = exp(-dt/T),
// b1 = 1 - T (1 - a)/dt, b0 = T (1 - a)/dt - a.
class ForceSensor : public InputProvider {
 public:
  // `source`: the force on the tool (ground axes, N) at the last accepted step, owned elsewhere
  // (the cutting process); read in accept(), which must run after the source's own accept().
  ForceSensor(double filter_hz, const Eigen::Vector3d* source);
  void evaluate(double, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd&) override {}
  void accept(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) override;
  void start(double t);  // the initial time: the filter starts at rest (reading 0), the source's value held from t
  void set_source(const Eigen::Vector3d* source) { source_ = source; }
  const Eigen::Vector3d& filtered() const { return filtered_; }  // the filter's output at the last accepted step
  // At a controller sample: the filtered force's mean since the previous sample (since start()
  // for the first; the trapezoidal rule over the accepted steps), which reading() then returns.
  const Eigen::Vector3d& sample();
  const Eigen::Vector3d& reading() const { return reading_; }
  // The reading carried forward over its delay to the middle of the next sample period (where the
  // controller holds what it computes from it): D = 2 T (the filter's) + h (the mean's, half a
  // period, and the hold's, half a period), linearly from the last two readings,
  // reading + (D / h) (reading - previous). Exact for a force linear in time; the mean of a
  // steady force is unchanged. The reading itself before a second sample.
  const Eigen::Vector3d& ahead() const { return ahead_; }
  double time_constant() const { return tau_; }

 private:
  double tau_;
  const Eigen::Vector3d* source_;
  Eigen::Vector3d stage_ = Eigen::Vector3d::Zero(), filtered_ = Eigen::Vector3d::Zero(), last_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero(), reading_ = Eigen::Vector3d::Zero();  // N s since the last sample, N
  Eigen::Vector3d ahead_ = Eigen::Vector3d::Zero();
  int samples_ = 0;
  double last_t_ = 0, window_ = 0;  // s, s since the last sample
};

struct ForceCompensationSettings {
  double filter_hz = 0;  // Hz, the sensor's cut-off
  double gain = 1;       // fraction of the measured force cancelled
};

// The inputs that cancel `gain` times a tool force at the present joint values: the holding inputs
// of f(q, 0, u) + gain Jᵀ F = 0 minus those of f(q, 0, u) = 0 (joints held, the model's other
// coordinates free). For an input-affine actuator law (the DC motor, f = Km (U - Kb q')/Ra) the
// difference is the same at every speed: U = -Ra (gain Jᵀ F)_j / Km.
class ForceCompensation {
 public:
  ForceCompensation(const Model& model, int frame, std::vector<int> joints, std::vector<int> actuators,
                    const Eigen::VectorXd& rest);
  // q: the present coordinates (the Jacobian's pose); returns false when a Newton solve fails.
  bool solve(double t, const Eigen::VectorXd& q, const Eigen::Vector3d& force, double gain, Eigen::VectorXd& inputs);
  const Eigen::VectorXd& joint_torques() const { return torques_; }  // J_jᵀ F·gain at the last solve, N m
  double residual() const { return hold_.residual(); }

 private:
  const Model& model_;
  Data data_;
  int frame_;
  std::vector<int> joints_;
  GravityCompensation hold_;
  Eigen::VectorXd qj_, load_, with_, without_, torques_, zero_;
};

struct ForceLoopSettings {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitY();  // unit, ground axes
  double setpoint = 0;      // N, the force on the tool along `direction` (as the force inputs Fx, Fy, Fz)
  double kp = 0;            // m/N
  double ki = 0;            // m/(N s)
  double start_time = 0;    // s, first sample of the loop (the shift is 0 before)
  double max_shift = 0.01;  // m: a larger |shift| stops the run (an unstable loop or an unreachable set point)
};

struct ForceLoopState {
  double integral = 0, shift = 0, error = 0, measured = 0;  // m, m, N, N
};

// One sample: measured force F on the tool (ground), period h. Returns the shift along the direction.
// f_k = n·F_k, e_k = setpoint - f_k, I_k = I_k-1 + ki h e_k, shift_k = kp e_k + I_k. Positive gains
// are stable where moving the set point along +n raises f (a cut whose pull into the material
// weakens as the tool leaves it); elsewhere the gains are negative.
double force_loop_update(const ForceLoopSettings& s, ForceLoopState& state, const Eigen::Vector3d& force, double h);

}  // namespace robomill::control
