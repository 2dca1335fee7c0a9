#pragma once
// The tool-point dynamics of a robot case, without cutting (`robomill modes CASE`, `robomill frf
// CASE`, docs/kr500.md): at the case's initial pose or at set points along its path (the poses of
// `robomill stability`, robot_stability.hpp), two linear models of the arm held at its set point:
//   - clamped: the controller's feedback coordinates held fixed (the motor sides of a joint-
//     compliant arm), the rest of the model free: K φ = ω² M φ (linear/modes.hpp);
//   - closed loop: the whole loop y' = A y + B F, X = C y of robot_stability.hpp (PID states,
//     motors and their back-EMF): its eigenvalues, each one's residue at the tool point.
// And the tool-point static stiffness of each, (J K⁻¹ Jᵀ)⁻¹ and (−C A⁻¹ B)⁻¹ (N/m, ground axes).
#include <Eigen/Dense>

#include <complex>
#include <string>
#include <vector>

#include "machining/robot_stability.hpp"

namespace robomill::machining {

// One eigenvalue pair λ, conj(λ) of the closed loop (Im λ > 0).
struct LoopMode {
  std::complex<double> eigenvalue;  // 1/s
  double frequency_hz = 0;          // |λ| / 2π, the undamped natural frequency
  double damping_ratio = 0;         // −Re λ / |λ|
  Eigen::Matrix3cd residue;         // R with H(ω) = Σ R/(iω − λ) + conj(R)/(iω − conj(λ)), m/(N s)
  double peak_compliance = 0;       // ‖R‖₂ / |Re λ|: the mode's share of |H| at its resonance, m/N
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // the tool point's motion (unit, ground axes)
};

// Every complex eigenvalue pair of the loop, by ascending frequency. UserError when A has a
// repeated eigenvalue whose eigenvectors are degenerate (no residues).
std::vector<LoopMode> loop_modes(const ClosedLoop& loop);

// The tool point's static compliance with the loop closed, −C A⁻¹ B (m/N); UserError when A is
// singular (a direction nothing holds).
Eigen::Matrix3d loop_static_compliance(const ClosedLoop& loop);

// The closed loop's tool-point receptance C (iωI − A)⁻¹ B at ω (rad/s), m/N, ground axes.
struct LoopFrfWorkspace {
  explicit LoopFrfWorkspace(const ClosedLoop& loop);
  Eigen::MatrixXcd sI_minus_A, solution;
  Eigen::PartialPivLU<Eigen::MatrixXcd> lu;
};
void loop_receptance(const ClosedLoop& loop, double omega, LoopFrfWorkspace& ws, Eigen::Matrix3cd& h);

struct PoseModes {
  double time = 0;                                     // s along the set point
  Eigen::Vector3d setpoint = Eigen::Vector3d::Zero();  // tool point set point, m
  Eigen::VectorXd q;                                   // the static state linearized about
  Eigen::VectorXd clamped_hz;         // ascending; empty when clamping leaves nothing (rigid joints)
  std::vector<Eigen::Vector3d> clamped_direction;  // the tool point's motion in each (unit)
  Eigen::Matrix3d clamped_compliance = Eigen::Matrix3d::Zero();  // J K⁻¹ Jᵀ, m/N
  std::vector<LoopMode> loop;
  Eigen::Matrix3d loop_compliance = Eigen::Matrix3d::Zero();     // −C A⁻¹ B, m/N
};

struct RobotModes {
  std::string model;
  std::vector<std::string> coordinates;  // the model's, in the order of PoseModes::q
  std::vector<std::string> clamped;  // the coordinates held for the clamped modes
  std::vector<PoseModes> poses;
};

// Reads the case (UserError FILE:LINE), needs a [controller]; along_path = 0: the initial pose.
RobotModes robot_modes(const std::string& case_file, int along_path, const LoopSettings& settings);

// The loop's first `count` lightly damped modes (damping ratio below max_damping_ratio): the
// structure's, not the controller's overdamped ones.
std::vector<LoopMode> first_structural_modes(const std::vector<LoopMode>& modes, int count,
                                             double max_damping_ratio = 0.3);

}  // namespace robomill::machining
