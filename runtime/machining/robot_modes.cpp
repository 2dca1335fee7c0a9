#include "machining/robot_modes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "linear/linearize.hpp"
#include "linear/modes.hpp"
#include "machining/robot_machining.hpp"
#include "simulate/case_file.hpp"

namespace robomill::machining {

std::vector<LoopMode> loop_modes(const ClosedLoop& loop) {
  const Eigen::ComplexEigenSolver<Eigen::MatrixXd> eig(loop.A, true);
  if (eig.info() != Eigen::Success) throw UserError("the closed loop's eigenvalue solver did not converge");
  const Eigen::MatrixXcd& V = eig.eigenvectors();
  // Left eigenvectors as the rows of V⁻¹ (wᵀ v = 1): A = V Λ V⁻¹ gives the residues C v wᵀ B.
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(V);
  const double cond_guard = 1e-12;
  if (!(std::abs(lu.determinant()) > 0) || lu.rcond() < cond_guard)
    throw UserError("the closed loop has a defective eigenvalue (its eigenvectors are degenerate): no modal residues");
  const Eigen::MatrixXcd W = lu.inverse();
  const Eigen::MatrixXcd Cc = loop.C_point.cast<std::complex<double>>(), Bc = loop.B_force.cast<std::complex<double>>();
  std::vector<LoopMode> out;
  for (Eigen::Index k = 0; k < eig.eigenvalues().size(); ++k) {
    const std::complex<double> l = eig.eigenvalues()[k];
    if (!(l.imag() > 1e-9 * std::abs(l))) continue;  // real poles and the lower halves of the pairs
    LoopMode m;
    m.eigenvalue = l;
    m.frequency_hz = std::abs(l) / (2 * M_PI);
    m.damping_ratio = -l.real() / std::abs(l);
    const Eigen::Vector3cd cv = Cc * V.col(k);
    m.residue = cv * (W.row(k) * Bc);
    m.peak_compliance = std::abs(l.real()) > 0 ? m.residue.operatorNorm() / std::abs(l.real())
                                                : std::numeric_limits<double>::infinity();
    // the tool point's motion: the real direction of cv with the largest extent
    Eigen::Vector3d best = Eigen::Vector3d::Zero();
    for (int s = 0; s < 180; ++s) {
      const Eigen::Vector3d d = (cv * std::polar(1.0, s * M_PI / 180)).real();
      if (d.norm() > best.norm()) best = d;
    }
    Eigen::Index imax;
    best.cwiseAbs().maxCoeff(&imax);
    if (best[imax] < 0) best = -best;  // deterministic sign
    if (best.norm() > 0) m.direction = best.normalized();
    out.push_back(m);
  }
  std::sort(out.begin(), out.end(), [](const LoopMode& a, const LoopMode& b) { return a.frequency_hz < b.frequency_hz; });
  return out;
}

Eigen::Matrix3d loop_static_compliance(const ClosedLoop& loop) {
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(loop.A);
  if (!lu.isInvertible())
    throw UserError("the closed loop's state matrix is singular: some direction of the tool point is held by nothing");
  return -loop.C_point * lu.solve(loop.B_force);
}

LoopFrfWorkspace::LoopFrfWorkspace(const ClosedLoop& loop)
    : sI_minus_A(loop.A.rows(), loop.A.cols()), solution(loop.A.rows(), 3), lu(int(loop.A.rows())) {}

void loop_receptance(const ClosedLoop& loop, double omega, LoopFrfWorkspace& ws, Eigen::Matrix3cd& h) {
  ws.sI_minus_A = -loop.A.cast<std::complex<double>>();
  ws.sI_minus_A.diagonal().array() += std::complex<double>(0, omega);
  ws.lu.compute(ws.sI_minus_A);
  ws.solution = ws.lu.solve(loop.B_force.cast<std::complex<double>>());
  h.noalias() = loop.C_point.cast<std::complex<double>>() * ws.solution;
}

std::vector<LoopMode> first_structural_modes(const std::vector<LoopMode>& modes, int count, double max_damping_ratio) {
  std::vector<LoopMode> out;
  for (const LoopMode& m : modes)
    if (int(out.size()) < count && m.damping_ratio < max_damping_ratio) out.push_back(m);
  return out;
}

RobotModes robot_modes(const std::string& case_file, int along_path, const LoopSettings& settings) {
  if (along_path < 0 || along_path > 10000) throw UserError("--along-path must be between 1 and 10000 poses");
  CaseSpec cs = read_case_file(case_file);
  const MachiningSpec spec = read_machining(case_file);
  if (!spec.controller)
    throw UserError(case_file + ": the modes of a robot case need its [controller] (the set point the arm is held at)");
  check_stability_case(spec);
  apply_to_case(spec, cs);
  const Model model = load_case_model(cs);
  const std::vector<StabilityPose> poses = stability_poses(spec, cs, model, along_path, settings);

  RobotModes r;
  r.model = model.name;
  r.coordinates = model.coordinate_names;
  // The clamped modes hold what the controller measures when that is not the joints themselves
  // (the motor sides behind joint springs); with the joints measured, clamping leaves no motion.
  const ControllerSpec& c = *spec.controller;
  if (!c.feedback.empty() && c.feedback != c.joints) r.clamped = c.feedback;
  const int frame = model.output_index(spec.milling->tool_frame);
  Data data(model);
  for (const StabilityPose& p : poses) {
    PoseModes m;
    m.time = p.time;
    m.setpoint = p.setpoint;
    m.q = p.loop.q;
    if (!r.clamped.empty()) {
      LinearSystem lin(model, r.clamped);
      linearize(model, data, lin, p.loop.q, p.loop.u, p.time);
      Modes modes(lin);
      compute_modes(lin, modes);
      m.clamped_hz = modes.frequencies_hz;
      Eigen::MatrixXd J(3, lin.size());
      frame_jacobian_translation(model, data, lin, frame, J);
      for (int k = 0; k < lin.size(); ++k) {
        const Eigen::Vector3d v = J * modes.shapes.col(k);
        m.clamped_direction.push_back(v.norm() > 0 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d::Zero());
      }
      m.clamped_compliance = J * lin.K.fullPivLu().solve(J.transpose());
    }
    m.loop = loop_modes(p.loop);
    m.loop_compliance = loop_static_compliance(p.loop);
    r.poses.push_back(std::move(m));
  }
  return r;
}

}  // namespace robomill::machining
