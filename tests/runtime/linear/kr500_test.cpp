// The KUKA KR500 models (models/kr500_rigid.toml, models/kr500_joint_compliant.toml) against an
// independent computation from the published data set (Robot_Model.m, "Version 1", of the
// GBT-ADL interactive-coupling robotic-milling simulation; docs/kr500.md):
//   - the tool point's pose against the standard-DH chain A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i),
//     theta_i = q_i + offset_i, written here from the source's table;
//   - the gravity torques against sum_i m_i g . dp_ci/dq_j, with dp/dq_j = z_{j-1} x (p - o_{j-1})
//     from the same chain and the source's centres of gravity;
//   - the joint-compliant model's first modes with the motor sides clamped against the 7-20 Hz that
//     heavy milling robots show in modal tests, and the tool-point stiffness (J K^-1 J^T)^-1 from
//     the joint stiffnesses against a second method (the linearized model's static deflection).
#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/model.hpp"
#include "core/registry.hpp"
#include "linear/frf.hpp"
#include "linear/linearize.hpp"
#include "linear/modes.hpp"
#include "runtime/linear/kr500_reference.hpp"

using namespace robomill;

namespace {

using namespace robomill::test::kr500;

Eigen::VectorXd random_joints(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-kPi, kPi);
  Eigen::VectorXd q(6);
  for (int i = 0; i < 6; ++i) q[i] = u(rng);
  return q;
}

}  // namespace

TEST_CASE("kr500: tool-point pose equals the published standard-DH chain", "[kr500][shipped]") {
  std::mt19937 rng(500);
  for (const char* name : {"kr500_rigid", "kr500_joint_compliant"}) {
    const Model model = load_model(name);
    REQUIRE(model.nq == (std::string(name) == "kr500_rigid" ? 6 : 12));
    Data data(model);
    const int tcp = model.output_index("tcp");
    REQUIRE(tcp >= 0);
    for (int k = 0; k < 8; ++k) {
      Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq);
      q.head<6>() = random_joints(rng);
      if (model.nq == 12) q.tail<6>() = random_joints(rng);  // the motor side moves no frame of the arm
      compute_outputs(model, data, 0, q, Eigen::VectorXd::Zero(model.nq));
      const Eigen::Matrix4d T = chain(q.head<6>())[6];
      CHECK((data.output_position.col(tcp) - T.block<3, 1>(0, 3)).cwiseAbs().maxCoeff() < 1e-12);
      CHECK((data.output_rotation.block<3, 3>(0, 3 * tcp) - T.block<3, 3>(0, 0)).cwiseAbs().maxCoeff() < 1e-12);
    }
  }
  // The zero pose: the tool horizontal along +x at (1.902, 0, 2.290) m.
  const Eigen::Matrix4d T0 = chain(Eigen::VectorXd::Zero(6))[6];
  CHECK((T0.block<3, 1>(0, 3) - Eigen::Vector3d(1.902, 0, 2.290)).norm() < 1e-12);
  CHECK(T0(0, 2) == Approx(1.0).epsilon(1e-14));
  // The initial pose: the tool's z axis (flange to tip) points straight down.
  const Model model = load_model("kr500_rigid");
  CHECK((model.initial_q - test_pose()).cwiseAbs().maxCoeff() < 1e-14);
  const Eigen::Matrix4d T = chain(test_pose())[6];
  CHECK(T(2, 2) == Approx(-1.0).epsilon(1e-14));
  CHECK(T(0, 3) == Approx(1.7548).margin(5e-5));
  CHECK(T(2, 3) == Approx(1.1630).margin(5e-5));
}

TEST_CASE("kr500: gravity torques equal the independent sum over the links", "[kr500][shipped]") {
  // At rest with the inputs zero the motors and the tool force do nothing: M qdd = f is gravity.
  std::mt19937 rng(21);
  for (const char* name : {"kr500_rigid", "kr500_joint_compliant"}) {
    const Model model = load_model(name);
    Data data(model);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nq), u = Eigen::VectorXd::Zero(model.nu);
    for (int k = 0; k < 8; ++k) {
      Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq);
      q.head<6>() = k == 0 ? test_pose() : random_joints(rng);
      if (model.nq == 12) q.tail<6>() = q.head<6>();  // springs unwound
      compute_dynamics(model, data, 0, q, zero, u);
      const Eigen::VectorXd Q = gravity_forces(q.head<6>());
      CHECK((data.forces.head<6>() - Q).norm() <= 1e-9 * Q.norm());
      if (model.nq == 12) CHECK(data.forces.tail<6>().norm() <= 1e-9 * Q.norm());
    }
  }
  // At the initial pose (docs/kr500.md): joint 2 holds 3.80 kN m, joint 3 0.72 kN m.
  const Eigen::VectorXd Q = gravity_forces(test_pose());
  CHECK(Q[1] == Approx(3804.2).margin(0.1));
  CHECK(Q[2] == Approx(720.2).margin(0.1));
  // The motors (seed Eq. 8 at rest: torque N Km U / Ra on the joint) hold that with
  // U = -Ra Q / (N Km): 3.2 V on joint 2 with the estimated drive; then the rigid arm is in equilibrium.
  const Model model = load_model("kr500_rigid");
  Data data(model);
  auto p = [&](const char* name) { return model.parameter_values[model.parameter_index(name)]; };
  Eigen::VectorXd u = Eigen::VectorXd::Zero(model.nu);
  for (int i = 0; i < 6; ++i) {
    const std::string k = i < 3 ? "_main" : "_wrist";
    u[model.input_index("U" + std::to_string(i + 1))] =
        -p(("Ra" + k).c_str()) * Q[i] / (p(("N" + std::to_string(i + 1)).c_str()) * p(("Km" + k).c_str()));
  }
  CHECK(u[1] == Approx(-3.204).margin(1e-3));
  compute_dynamics(model, data, 0, test_pose(), Eigen::VectorXd::Zero(6), u);
  CHECK(data.forces.norm() < 1e-9 * Q.norm());
}

TEST_CASE("kr500: clamped-motor modes and tool-point stiffness from the EMA joint stiffness",
          "[kr500][linear][shipped]") {
  Model model = load_model("kr500_joint_compliant");
  Data data(model);
  const Eigen::VectorXd q = test_pose();
  // Motor sides where they hold the links still at q: k (th - q) balances gravity, th = q - Q/k.
  const Eigen::VectorXd Q = gravity_forces(q);
  Eigen::VectorXd x(12);
  x.head<6>() = q;
  for (int i = 0; i < 6; ++i) x[6 + i] = q[i] - Q[i] / kJointStiffness[i];
  LinearSystem lin(model, {"th1", "th2", "th3", "th4", "th5", "th6"});
  linearize(model, data, lin, x, Eigen::VectorXd::Zero(model.nu));
  CHECK(lin.residual.norm() < 1e-6 * Q.norm());  // an equilibrium indeed
  CHECK(equilibrium_warnings(model, lin).empty());

  // The joint springs are the stiffness: K = diag(k) plus gravity's (a few per mille of k2 at most).
  for (int i = 0; i < 6; ++i)
    CHECK(lin.K(i, i) == Approx(kJointStiffness[i]).epsilon(0.05));

  Modes modes(lin);
  compute_modes(lin, modes);
  // Computed at this pose: 7.48, 14.63, 22.81, 58.99, 126.88, 820.13 Hz. Heavy milling robots show
  // their first modes at 7-20 Hz in modal tests (docs/kr500.md): the first two lie there, the
  // third is 14 % above (joint 6's 820 Hz is its 0.034 kg m^2 flange and spindle on 0.9e6 N m/rad).
  const std::array<double, 6> expected = {7.48, 14.63, 22.81, 58.99, 126.88, 820.13};
  for (int r = 0; r < 6; ++r) CHECK(modes.frequencies_hz(r) == Approx(expected[r]).margin(0.01));
  for (int r = 0; r < 2; ++r) {
    CHECK(modes.frequencies_hz(r) > 7.0);
    CHECK(modes.frequencies_hz(r) < 20.0);
  }

  // Tool-point stiffness from the joint stiffnesses: C = J K^-1 J^T, its inverse.
  const Eigen::Matrix<double, 3, 6> J = tool_jacobian(q);
  Eigen::MatrixXd jt(3, 6);
  frame_jacobian_translation(model, data, lin, model.output_index("tcp"), jt);
  CHECK((jt - J).cwiseAbs().maxCoeff() < 1e-12);
  Eigen::Matrix<double, 6, 6> Kinv = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < 6; ++i) Kinv(i, i) = 1 / kJointStiffness[i];
  const Eigen::Matrix3d C = J * Kinv * J.transpose();
  const Eigen::Matrix3d K_tool = C.inverse();
  const Eigen::Vector3d directional(1 / C(0, 0), 1 / C(1, 1), 1 / C(2, 2));  // N/m, a force along x, y, z
  // Computed at this pose (N/um): a force along x 0.886, y 0.732, z 2.610; principal 0.732, 0.822,
  // 3.392. The published range of robots' tool-point stiffness, 0.5-1 N/um, holds in the cutting
  // plane (x, y: the tool points down); along the tool (z) the arm is stiffer, its joints 2 and 3
  // pushing along their arms.
  const Eigen::Vector3d principal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(K_tool).eigenvalues();
  INFO("directional stiffness N/um: " << directional.transpose() / 1e6);
  INFO("principal stiffness N/um: " << principal.transpose() / 1e6);
  CHECK(directional[0] / 1e6 == Approx(0.886).margin(0.001));
  CHECK(directional[1] / 1e6 == Approx(0.732).margin(0.001));
  CHECK(directional[2] / 1e6 == Approx(2.610).margin(0.001));
  CHECK(principal[2] / 1e6 == Approx(3.392).margin(0.001));
  for (int i = 0; i < 2; ++i) {
    CHECK(directional[i] > 0.5e6);
    CHECK(directional[i] < 1e6);
    CHECK(principal[i] > 0.5e6);
    CHECK(principal[i] < 1e6);
  }

  // Second method: the static deflection of the linearized model (gravity's stiffness included)
  // under a tool force, J lin.K^-1 J^T, agrees with the joint-stiffness formula to within gravity's
  // share (computed: 0.024 % of |C|; x -0.03 %, z +0.003 %).
  const Eigen::Matrix3d C_lin = J * lin.K.ldlt().solve(J.transpose());
  CHECK((C_lin - C).norm() < 1e-3 * C.norm());
  CHECK((C_lin - C).norm() > 1e-5 * C.norm());  // gravity's stiffness is in lin.K
  // The tool-point receptance (`robomill frf`) starts from that compliance: at 0.01 Hz, 1e-3 of C.
  FrfWorkspace ws(lin, 3);
  Eigen::MatrixXcd h(3, 3);
  receptance(lin, jt, 2 * kPi * 0.01, ws, h);
  CHECK((h.real() - C).norm() < 1e-3 * C.norm());
  CHECK(1 / C(0, 0) == Approx(0.886e6).epsilon(1e-3));
}
