// The tool-point dynamics of a robot case held at its set point (machining/robot_modes.hpp) on the
// KUKA KR500 side-milling cases (cases/kr500/, docs/kr500.md). References:
//   - the closed loop's static compliance against the joint-stiffness formula J K⁻¹ Jᵀ from the
//     published DH chain (tests/runtime/linear/kr500_reference.hpp): the PI loops hold the motor
//     angles exactly at rest, so the tool point meets the joint springs alone;
//   - each closed-loop eigenvalue λ against a second assembly of the loop, in the frequency domain:
//     M λ² + C λ + K + G_u (kp + ki/λ) P (P picks the motor angles the PIDs measure) is singular;
//   - the residues against the state-space receptance C (iωI − A)⁻¹ B near each resonance;
//   - along the path: each pose's link angles put the DH chain's tool point on the set point, and
//     its clamped modes are those of the model with the motors at th = q − Q/k, Q the chain's
//     gravity torques; the first mode's shift along the 0.5 m pass against the published "up to
//     40 %" (Cordes, Hintze & Altintas, RCIM 55 (2019)).
#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <complex>
#include <string>

#include "core/model.hpp"
#include "core/registry.hpp"
#include "linear/linearize.hpp"
#include "linear/modes.hpp"
#include "machining/robot_machining.hpp"
#include "machining/robot_modes.hpp"
#include "runtime/linear/kr500_reference.hpp"
#include "simulate/case_file.hpp"

using namespace robomill;
using namespace robomill::machining;
namespace kr = robomill::test::kr500;

namespace {

std::string case_path(const char* name) { return std::string(ROBOMILL_SOURCE_DIR) + "/cases/kr500/" + name; }

// The joint-stiffness compliance of the tool point at link angles q: J diag(1/k) Jᵀ.
Eigen::Matrix3d joint_spring_compliance(const Eigen::VectorXd& q) {
  const Eigen::Matrix<double, 3, 6> J = kr::tool_jacobian(q);
  Eigen::Matrix<double, 6, 6> Kinv = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < 6; ++i) Kinv(i, i) = 1 / kr::kJointStiffness[i];
  return J * Kinv * J.transpose();
}

}  // namespace

TEST_CASE("robot modes: KR500 closed loop, static stiffness and eigenvalues by a second assembly",
          "[robot_modes][kr500][machining]") {
  const std::string file = case_path("side_mill_al7075.toml");
  const RobotModes r = robot_modes(file, 0, {});
  REQUIRE(r.poses.size() == 1);
  const PoseModes& p = r.poses[0];
  REQUIRE(r.clamped == std::vector<std::string>{"th1", "th2", "th3", "th4", "th5", "th6"});
  // The pose: the links at the model's initial pose (the IK of the initial set point), the motors
  // winding the springs by the chain's gravity torques.
  const Eigen::VectorXd q = p.q.head<6>();
  CHECK((q - kr::test_pose()).cwiseAbs().maxCoeff() < 1e-8);
  const Eigen::VectorXd Q = kr::gravity_forces(q);
  for (int i = 0; i < 6; ++i) CHECK(p.q[6 + i] == Approx(q[i] - Q[i] / kr::kJointStiffness[i]).margin(1e-9));

  // Clamped modes: those of docs/kr500.md (tests/runtime/linear/kr500_test.cpp).
  REQUIRE(p.clamped_hz.size() == 6);
  CHECK(p.clamped_hz[0] == Approx(7.48).margin(0.01));
  CHECK(p.clamped_hz[1] == Approx(14.63).margin(0.01));
  CHECK(p.clamped_hz[2] == Approx(22.81).margin(0.01));

  // Static stiffness: clamped and closed loop equal (the integral action holds th), both the
  // joint springs' within gravity's share (0.03 %).
  const Eigen::Matrix3d C = joint_spring_compliance(q);
  CHECK((p.clamped_compliance - C).norm() < 1e-3 * C.norm());
  CHECK((p.loop_compliance - p.clamped_compliance).norm() < 1e-8 * C.norm());
  CHECK(1e-6 / p.loop_compliance(0, 0) == Approx(0.886).margin(0.001));
  CHECK(1e-6 / p.loop_compliance(1, 1) == Approx(0.732).margin(0.001));
  CHECK(1e-6 / p.loop_compliance(2, 2) == Approx(2.610).margin(0.001));

  // The closed loop's lightly damped modes (computed: 7.30 Hz, 5.3 %, along y; 14.36 Hz, 8.9 %,
  // mostly z; 22.94 Hz, 4.4 %, mostly x): the clamped modes lowered a little by the motors'
  // finite stiffness, damped by the motors' back-EMF and the PI loops.
  const std::vector<LoopMode> first = first_structural_modes(p.loop, 3);
  REQUIRE(first.size() == 3);
  CHECK(first[0].frequency_hz == Approx(7.30).margin(0.01));
  CHECK(first[0].damping_ratio == Approx(0.053).margin(0.001));
  CHECK(std::abs(first[0].direction.y()) > 0.99);
  CHECK(first[1].frequency_hz == Approx(14.36).margin(0.01));
  CHECK(std::abs(first[1].direction.z()) > 0.9);
  CHECK(first[2].frequency_hz == Approx(22.94).margin(0.01));
  CHECK(first[2].damping_ratio == Approx(0.044).margin(0.001));
  CHECK(std::abs(first[2].direction.x()) > 0.85);
  for (int k = 0; k < 3; ++k) CHECK(first[k].frequency_hz < 1.02 * p.clamped_hz[k]);

  // Second assembly: the loop in the frequency domain at each eigenvalue.
  CaseSpec cs = read_case_file(file);
  const MachiningSpec spec = read_machining(file);
  apply_to_case(spec, cs);
  const Model model = load_case_model(cs);
  Data data(model);
  // the static inputs: gravity held through the actuators (p.q is the loop's rest state)
  LinearSystem lin(model, {});
  Eigen::VectorXd u = Eigen::VectorXd::Zero(model.nu);
  {
    // the inputs that hold p.q: f(p.q, 0, u) = 0 on the motor rows, linear in u
    compute_dynamics_and_jacobians(model, data, 0, p.q, Eigen::VectorXd::Zero(model.nq), Eigen::VectorXd::Zero(model.nq), u);
    Eigen::MatrixXd G(model.nq, 6);
    for (int i = 0; i < 6; ++i) G.col(i) = data.dforces_du.col(model.input_index("U" + std::to_string(i + 1)));
    const Eigen::VectorXd v = G.colPivHouseholderQr().solve(-data.forces);
    for (int i = 0; i < 6; ++i) u[model.input_index("U" + std::to_string(i + 1))] = v[i];
  }
  linearize(model, data, lin, p.q, u);
  CHECK(lin.residual.norm() < 1e-6 * Q.norm());
  const ControllerSpec& ctl = *spec.controller;
  Eigen::MatrixXcd Gu = Eigen::MatrixXcd::Zero(model.nq, model.nq);  // G_u (kp + ki/λ) P, per λ
  for (const LoopMode& m : p.loop) {
    const std::complex<double> s = m.eigenvalue;
    Gu.setZero();
    for (int i = 0; i < 6; ++i) {
      const int fb = model.coordinate_index(ctl.feedback[i]);
      const Eigen::VectorXd g = data.dforces_du.col(model.input_index(ctl.actuators[i]));
      Gu.col(fb) += g.cast<std::complex<double>>() * (ctl.gains[i].kp + ctl.gains[i].ki / s);
    }
    const Eigen::MatrixXcd Z = lin.M.cast<std::complex<double>>() * s * s + lin.C.cast<std::complex<double>>() * s +
                               lin.K.cast<std::complex<double>>() + Gu;
    const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXcd>(Z).singularValues();
    INFO("mode at " << m.frequency_hz << " Hz: singular values " << sv(sv.size() - 1) << " / " << sv(0));
    CHECK(sv(sv.size() - 1) < 1e-9 * sv(0));
  }

  // The residues: near the first mode's resonance its term dominates the receptance.
  ClosedLoop loop;
  {
    const std::vector<StabilityPose> poses = stability_poses(spec, cs, model, 0, {});
    loop = poses[0].loop;
  }
  LoopFrfWorkspace ws(loop);
  Eigen::Matrix3cd h;
  const LoopMode& m1 = first[0];
  const double w1 = m1.eigenvalue.imag();
  loop_receptance(loop, w1, ws, h);
  Eigen::Matrix3cd modal = Eigen::Matrix3cd::Zero();
  for (const LoopMode& m : p.loop)
    modal += m.residue / (std::complex<double>(0, w1) - m.eigenvalue) +
             m.residue.conjugate() / (std::complex<double>(0, w1) - std::conj(m.eigenvalue));
  // the yy term, along the first mode: the complex modes carry it to 2 % (the rest: real poles)
  CHECK(std::abs(modal(1, 1) - h(1, 1)) < 0.02 * std::abs(h(1, 1)));
  CHECK(m1.peak_compliance == Approx(std::abs(h(1, 1))).epsilon(0.1));
  CHECK(m1.peak_compliance * 1e6 == Approx(13.85).margin(0.05));  // um/N, computed
}

TEST_CASE("robot modes: KR500 first modes along a 0.5 m pass towards the base", "[robot_modes][kr500][machining]") {
  const RobotModes r = robot_modes(case_path("reach_pass_al7075.toml"), 11, {});
  REQUIRE(r.poses.size() == 11);
  const Model model = load_model("kr500_joint_compliant");
  Data data(model);
  for (const PoseModes& p : r.poses) {
    const Eigen::VectorXd q = p.q.head<6>();
    // the links at the IK of the set point: the published chain's tool point is on it
    CHECK((kr::chain(q)[6].block<3, 1>(0, 3) - p.setpoint).norm() < 1e-8);
    // the clamped modes are the model's with the motors at th = q - Q/k
    const Eigen::VectorXd Q = kr::gravity_forces(q);
    Eigen::VectorXd x(12);
    x.head<6>() = q;
    for (int i = 0; i < 6; ++i) x[6 + i] = q[i] - Q[i] / kr::kJointStiffness[i];
    LinearSystem lin(model, r.clamped);
    linearize(model, data, lin, x, Eigen::VectorXd::Zero(model.nu));
    Modes modes(lin);
    compute_modes(lin, modes);
    CHECK((modes.frequencies_hz - p.clamped_hz).cwiseAbs().maxCoeff() < 1e-6);
    // the static stiffness in the cutting plane stays in or near the published 0.5-1 N/um
    CHECK(1e-6 / p.loop_compliance(0, 0) > 0.5);
    CHECK(1e-6 / p.loop_compliance(0, 0) < 1.0);
    CHECK(1e-6 / p.loop_compliance(1, 1) > 0.5);
    CHECK(1e-6 / p.loop_compliance(1, 1) < 1.6);
    CHECK((p.loop_compliance - joint_spring_compliance(q)).norm() < 1e-3 * joint_spring_compliance(q).norm());
  }
  // Computed: the first mode (joint 1 swaying the arm) from 7.48 Hz at 1.755 m to 10.25 Hz at
  // 1.227 m, +37 % (closed loop 7.30 to 10.11 Hz, +38 %); the second +8 %, the third -4 %.
  const double f0 = r.poses.front().clamped_hz[0], f1 = r.poses.back().clamped_hz[0];
  CHECK(f0 == Approx(7.48).margin(0.01));
  CHECK(f1 == Approx(10.25).margin(0.01));
  CHECK((f1 - f0) / f0 < 0.40);  // within the published "up to 40 %"
  CHECK((f1 - f0) / f0 > 0.30);
  const double l0 = first_structural_modes(r.poses.front().loop, 1)[0].frequency_hz;
  const double l1 = first_structural_modes(r.poses.back().loop, 1)[0].frequency_hz;
  CHECK(l0 == Approx(7.30).margin(0.01));
  CHECK(l1 == Approx(10.11).margin(0.01));
  CHECK(r.poses.back().clamped_hz[1] / r.poses.front().clamped_hz[1] == Approx(1.08).margin(0.01));
  CHECK(r.poses.back().clamped_hz[2] / r.poses.front().clamped_hz[2] == Approx(0.964).margin(0.01));
  // the stiffness at the path's end (N/um, computed): along x 0.828, along y 1.481 (the arm folded
  // in, joint 1's lever shorter), along z 4.810
  const Eigen::Matrix3d& c_end = r.poses.back().loop_compliance;
  CHECK(1e-6 / c_end(0, 0) == Approx(0.828).margin(0.001));
  CHECK(1e-6 / c_end(1, 1) == Approx(1.481).margin(0.001));
  CHECK(1e-6 / c_end(2, 2) == Approx(4.810).margin(0.001));
}
