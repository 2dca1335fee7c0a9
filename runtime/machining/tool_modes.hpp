#pragma once
// [milling.tool_modes] in the time-domain robot run: the spindle and tool modes in series at the
// robot's tool point. The tip is the robot's tool frame plus sum_k d_k q_k, each mode
// m_k q_k'' + c_k q_k' + k_k q_k = d_k . F under the cutting force F at the tip, which the robot
// gets at its tool frame too: the receptances add, as `robomill stability` assumes
// (robot_stability.cpp, add_series_modes).
//
// The modes are a linear block with constant coefficients, so each step integrates them exactly
// (the matrix exponential of the step, Van Loan's block form) for a force linear between the
// step's ends; the tip's deflection is then affine in the step-end force and the cut solves the
// two together inside every trial state of the robot's implicit step (milling/tip_compliance.hpp):
// no lag between robot, modes and force, no stability limit from the modes' stiffness, no period
// error of the free vibration at any step. What the step does approximate is the force between
// the ends (linear): a force at the mode's frequency is felt with the gain sinc^2(w h / 2), 0.95 at
// 8 steps per period (min_steps_per_tool_mode_period), 0.987 at 16, second order in the step like
// the robot's own trapezoidal rule.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "milling/lobes.hpp"
#include "milling/tip_compliance.hpp"

namespace robomill::machining {

// The least integrator steps per period of the fastest tool mode a run takes (the force's linear
// interpolation then keeps 95 % of its amplitude at that frequency, above).
constexpr double min_steps_per_tool_mode_period = 8;

// Empty when `step` (s) resolves the fastest mode of `modes` with min_steps_per_tool_mode_period,
// else what is wrong and the steps_per_revolution that would do at `spindle_speed` (rad/s).
std::string tool_mode_step_problem(const milling::ModalDynamics& modes, double step, double spindle_speed);

class SeriesToolModes : public milling::TipCompliance {
 public:
  // At rest (q = q' = 0).
  explicit SeriesToolModes(const milling::ModalDynamics& modes);

  void deflection_map(double t, Eigen::Vector3d& a, Eigen::Matrix3d& G) override;
  Eigen::Vector3d deflection() const override;
  void start(double t, const Eigen::Vector3d& force) override;
  void accept(double t, const Eigen::Vector3d& force) override;

  int size() const { return int(modes_.size()); }
  const std::vector<milling::DirectedMode>& modes() const { return modes_; }
  // The accepted state: each mode's displacement along its direction (m) and its rate (m/s).
  const Eigen::VectorXd& displacements() const { return q_; }
  const Eigen::VectorXd& rates() const { return v_; }
  // Output columns: tool_mode_1 ... (m, along each direction), tool_deflection_x, _y, _z (m, ground).
  std::vector<std::string> column_names() const;
  void column_values(std::vector<double>& values) const;  // appended

 private:
  // One mode's exact map over h: x(h) = Phi x(0) + g0 f(0) + g1 f(h), x = (q, q'), f linear in between.
  struct StepMap {
    Eigen::Matrix2d Phi;
    Eigen::Vector2d g0, g1;
  };
  void update_maps(double h);  // for the step h (kept while h does not change)

  std::vector<milling::DirectedMode> modes_;
  Eigen::VectorXd q_, v_, f_;  // accepted displacements, rates, modal forces d . F
  double t_ = 0;
  Eigen::Vector3d force_ = Eigen::Vector3d::Zero();
  double map_step_ = -1;
  std::vector<StepMap> maps_;
};

}  // namespace robomill::machining
