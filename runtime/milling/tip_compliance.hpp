#pragma once
// A compliance in series at the tool point (the spindle and tool modes of a robot case,
// machining/tool_modes.hpp): the tool tip is the model's tool frame plus a deflection under the
// cutting force of the same instant. Over the step from the last accepted state to t the
// deflection is affine in the force at t, d = a + G F (a linear block integrated exactly, its force
// linear over the step), so the cut solves tip and force together at every trial state of the
// implicit step (solve_tip_force): the robot, the modes and the force stay in one implicit step.
#include <Eigen/Dense>

namespace robomill::milling {

class TipCompliance {
 public:
  virtual ~TipCompliance() = default;
  // The deflection of the step from the accepted time to t under the force F at t: d = a + G F
  // (ground axes; m, m/N). At the accepted time G = 0 and a is the accepted deflection. Changes no
  // state (a cache of the step's coefficients only).
  virtual void deflection_map(double t, Eigen::Vector3d& a, Eigen::Matrix3d& G) = 0;
  virtual Eigen::Vector3d deflection() const = 0;  // at the accepted time, m, ground axes
  // The state at t, the force F there (N, ground axes): the start, and each accepted step's end.
  virtual void start(double t, const Eigen::Vector3d& force) = 0;
  virtual void accept(double t, const Eigen::Vector3d& force) = 0;
};

// The cut's force at a trial tip, for solve_tip_force: at() returns the ground force at the tip
// (N) and leaves d(force)/d(tip) in `jacobian` (N/m, ground force per tip coordinate).
struct TipForce {
  virtual ~TipForce() = default;
  virtual Eigen::Vector3d at(const Eigen::Vector3d& tip) = 0;
  Eigen::Matrix3d jacobian = Eigen::Matrix3d::Zero();
};

// Solves F = force(base + S F), S the tip's shift per ground newton: `centre` ends at the tip.
// The step-end compliance is a small fraction of the modes' static one (under 0.1 of it at 8
// steps per mode period), so Newton contracts fast where the force is smooth in the tip. Where it
// jumps with the tip (a tooth's edge force switching on as its chip appears, tens of newtons)
// there may be no F with F = force(tip(F)): the iterates then cycle across the switch, and the tip
// stays on it with the combination of the two sides' forces that holds it there (Filippov's
// solution of a discontinuous right-hand side), found by bisection between them. Returns the
// force, NaN when neither converged (the integrator then redoes the step shorter).
Eigen::Vector3d solve_tip_force(const Eigen::Vector3d& base, const Eigen::Matrix3d& S, const Eigen::Vector3d& guess,
                                TipForce& force, Eigen::Vector3d& centre);

}  // namespace robomill::milling
