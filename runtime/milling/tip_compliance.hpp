#pragma once
// A compliance in series at the tool point (the spindle and tool modes of a robot case,
// machining/tool_modes.hpp): the tool tip is the model's tool frame plus a deflection under the
// cutting force of the same instant. Over the step from the last accepted state to t the
// deflection is affine in the force at t, d = a + G F (a linear block integrated exactly, its force
// linear over the step), so the cut solves tip and force together at every trial state of the
// implicit step (solve_tip_force): the robot, the modes and the force stay in one implicit step.
#include <Eigen/Dense>
#include <cmath>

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

// Newton on F = force(base + S F): the tip `centre` (in) starts at base, ends at the solution;
// force(c) returns the ground force at the tip c and `jacobian` then holds d(force)/d(c) (ground
// force per tip coordinate), S the tip's shift per ground newton. The step-end compliance is a
// small fraction of the modes' static one (under 0.1 of it at 8 steps per mode period), so the
// iteration contracts fast where the force is smooth in the tip. Where it jumps with the tip (a
// tooth's edge force switching on as its chip appears, tens of newtons) there may be no F with
// F = force(tip(F)): the iterates then cycle across the switch, and the tip stays on it with the
// combination of the two sides' forces that holds it there (Filippov's solution of a discontinuous
// right-hand side), found by bisection on the segment between them. Returns the force, NaN when
// neither converged (the integrator then redoes the step shorter).
template <class Force>
Eigen::Vector3d solve_tip_force(const Eigen::Vector3d& base, const Eigen::Matrix3d& S, const Eigen::Vector3d& guess,
                                Force&& force, const Eigen::Matrix3d& jacobian, Eigen::Vector3d& centre) {
  const auto converged = [](const Eigen::Vector3d& r, const Eigen::Vector3d& F) {
    return r.norm() <= 1e-12 * (F.norm() + 1.0);  // N: a pN floor at no force
  };
  Eigen::Vector3d F = guess;
  for (int i = 0; i < 20; ++i) {
    centre = base + S * F;
    const Eigen::Vector3d at_tip = force(centre);
    const Eigen::Vector3d r = F - at_tip;
    if (converged(r, at_tip)) return at_tip;
    const Eigen::Matrix3d J = Eigen::Matrix3d::Identity() - jacobian * S;
    F -= J.partialPivLu().solve(r);
  }
  // the switch between F (side a) and the force its tip gets (side b): where along the segment
  // the force at the tip turns from pulling towards b to pulling back towards a
  const Eigen::Vector3d Fa = F;
  centre = base + S * Fa;
  const Eigen::Vector3d jump = force(centre) - Fa;
  const auto pull = [&](double l) {
    centre = base + S * (Fa + l * jump);
    return (force(centre) - (Fa + l * jump)).dot(jump);
  };
  if (!(pull(1) < 0)) return Eigen::Vector3d::Constant(std::nan(""));
  const double span = (S * jump).norm();  // m, the tip's travel across the segment
  double lo = 0, hi = 1;
  while ((hi - lo) * span > 1e-15 && hi - lo > 1e-15)  // m: the tip on the switch to round-off
    (pull(0.5 * (lo + hi)) > 0 ? lo : hi) = 0.5 * (lo + hi);
  centre = base + S * (Fa + hi * jump);
  force(centre);  // the workspace at the tip
  return Fa + hi * jump;
}

}  // namespace robomill::milling
