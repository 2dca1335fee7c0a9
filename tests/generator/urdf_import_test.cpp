// URDF import (generator/urdf_import.cpp): the imported arm against the same arm written by hand.
#include "urdf_import.hpp"

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/error.hpp"
#include "core/registry.hpp"
#include "test_support.hpp"

using namespace robomill;
namespace fs = std::filesystem;

namespace {
const std::string data_dir = std::string(ROBOMILL_SOURCE_DIR) + "/tests/data/urdf/";

double relative_gap(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}
}  // namespace

// Reference: tests/data/urdf/arm6_by_hand.toml, the same 6R arm written by hand with other
// transform chains (the general joint axis through rotx instead of rotz-roty, link 6's rotated
// inertia as a frame of its own), so the generator, not the importer, does that geometry there.
TEST_CASE("an imported URDF arm has the mass matrix, forces and tool pose of the arm written by hand",
          "[urdf]") {
  const fs::path dir = test::scratch_dir("urdf");
  const auto r = test::run_command(std::string(ROBOMILL_CLI) + " import-urdf " + data_dir + "arm6.urdf --tool tool0 --out " +
                                   (dir / "arm6.toml").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("6 coordinates, 6 bodies") != std::string::npos);
  CHECK(r.output.find("root link 'base_link' is fixed") != std::string::npos);  // its inertia is left out, said so

  Model imported = load_model((dir / "arm6.toml").string());
  Model by_hand = load_model(data_dir + "arm6_by_hand.toml");
  REQUIRE(imported.nq == 6);
  REQUIRE(imported.nu == 9);
  Data di(imported), dh(by_hand);
  std::mt19937 rng(11);
  for (int k = 0; k < 50; ++k) {
    const Eigen::VectorXd q = test::random_vector(rng, 6, M_PI), qd = test::random_vector(rng, 6, 2.0);
    const Eigen::VectorXd u = test::random_vector(rng, 9, 50.0), zero6 = Eigen::VectorXd::Zero(6),
                          zero9 = Eigen::VectorXd::Zero(9);
    // gravity torques: f at rest with no input
    compute_dynamics(imported, di, 0, q, zero6, zero9);
    compute_dynamics(by_hand, dh, 0, q, zero6, zero9);
    CHECK(relative_gap(di.mass_matrix, dh.mass_matrix) < 1e-12);
    CHECK(relative_gap(di.forces, dh.forces) < 1e-12);
    // Coriolis, damping of joint 2, actuators and the tool-point force
    compute_dynamics(imported, di, 0, q, qd, u);
    compute_dynamics(by_hand, dh, 0, q, qd, u);
    CHECK(relative_gap(di.forces, dh.forces) < 1e-12);
    compute_outputs(imported, di, 0, q, qd);
    compute_outputs(by_hand, dh, 0, q, qd);
    CHECK(relative_gap(di.output_position, dh.output_position) < 1e-12);
    CHECK(relative_gap(di.output_rotation, dh.output_rotation) < 1e-12);
  }
  fs::remove_all(dir);
}

TEST_CASE("what a URDF holds that the model format cannot is refused with the file and line", "[urdf]") {
  const fs::path dir = test::scratch_dir("urdf_bad");
  std::ifstream in(data_dir + "arm6.urdf");
  const std::string arm((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto attempt = [&](const std::string& text, const std::string& extra) {
    std::ofstream(dir / "bad.urdf") << text;
    return test::run_command(std::string(ROBOMILL_CLI) + " import-urdf " + (dir / "bad.urdf").string() + extra +
                             " --out " + (dir / "out.toml").string());
  };
  SECTION("a tool link the robot does not have") {
    const auto r = attempt(arm, " --tool spindle");
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("the tool link 'spindle' is not a link of the robot") != std::string::npos);
  }
  SECTION("a floating joint") {
    std::string text = arm;
    text.replace(text.find("type=\"continuous\""), 17, "type=\"floating\"  ");
    const auto r = attempt(text, " --tool tool0");
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("bad.urdf:83: joint 'joint_6' is floating") != std::string::npos);
  }
  SECTION("an inertia with a negative principal moment") {
    std::string text = arm;
    text.replace(text.find("ixx=\"0.5\""), 9, "ixx=\"-0.5\"");
    const auto r = attempt(text, " --tool tool0");
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("bad.urdf:62: link 'link_4': the inertia tensor has a negative principal moment -0.5") != std::string::npos);
  }
  SECTION("an inertia no mass distribution has: Ixx > Iyy + Izz") {
    std::string text = arm;
    text.replace(text.find("ixx=\"0.5\""), 9, "ixx=\"0.7\"");  // 0.7 > 0.5 + 0.1
    const auto r = attempt(text, " --tool tool0");
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("bad.urdf:62: link 'link_4': the inertia tensor violates the triangle inequality: principal moment 0.7 > 0.5 + 0.1") !=
          std::string::npos);
  }
  SECTION("a negative mass") {
    std::string text = arm;
    text.replace(text.find("<mass value=\"18\"/>"), 19, "<mass value=\"-18\"/>");
    const auto r = attempt(text, " --tool tool0");
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("bad.urdf:62: link 'link_4' has mass -18 kg") != std::string::npos);
  }
  SECTION("--armature naming no moving joint, or not a value >= 0") {
    for (const std::string flag : {" --armature joint_9=0.1", " --armature joint_2=nan", " --armature joint_2=-1",
                                   " --armature joint_2", " --armature joint_2=1 --armature joint_2=2"}) {
      INFO(flag);
      const auto r = attempt(arm, " --tool tool0" + flag);
      CHECK(r.exit_code == 2);
      CHECK(r.output.find("--armature joint_") != std::string::npos);
    }
  }
  SECTION("not XML at all") {
    const auto r = attempt("<robot name=\"x\"><link name=", " --tool tool0");
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("not a valid URDF") != std::string::npos);
  }
  CHECK_FALSE(fs::exists(dir / "out.toml"));  // nothing written
  fs::remove_all(dir);
}

// Reference: the cart-pendulum's closed form. Cart mass m1 on a rail along x, pendulum of mass m2
// with its centre l below the pivot, central inertia Iyy about the swing axis y, gravity -z:
// M = [[m1 + m2, -m2 l cos th], [-m2 l cos th, m2 l^2 + Iyy]], f at rest = [0, -m2 g l sin th].
TEST_CASE("an imported prismatic-revolute URDF has the cart-pendulum's closed-form dynamics", "[urdf]") {
  const fs::path dir = test::scratch_dir("urdf_cart");
  const auto r = test::run_command(std::string(ROBOMILL_CLI) + " import-urdf " + data_dir +
                                   "cart_pendulum.urdf --tool bob --out " + (dir / "cart.toml").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  Model m = load_model((dir / "cart.toml").string());
  REQUIRE(m.nq == 2);
  CHECK(m.initial_q[0] == Approx(0.3));  // 0 is outside the rail's limits [0.1, 0.5]: their middle
  Data d(m);
  const double m1 = 3, m2 = 2, l = 0.4, Iyy = 0.02, g = 9.81;
  std::mt19937 rng(5);
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd q = test::random_vector(rng, 2, 2.0);
    compute_dynamics(m, d, 0, q, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(m.nu));
    const double c = std::cos(q[1]), s = std::sin(q[1]);
    CHECK(d.mass_matrix(0, 0) == Approx(m1 + m2).epsilon(1e-13));
    CHECK(d.mass_matrix(0, 1) == Approx(-m2 * l * c).margin(1e-13));
    CHECK(d.mass_matrix(1, 1) == Approx(m2 * l * l + Iyy).epsilon(1e-13));
    CHECK(d.forces[0] == Approx(0).margin(1e-12));
    CHECK(d.forces[1] == Approx(-m2 * g * l * s).margin(1e-12));
  }
  fs::remove_all(dir);
}

// Reference: a point mass m at a point p adds m Jp' Jp to M (Jp: the point's translational
// Jacobian, here the tool point's, the generated output Jacobian); an armature a on coordinate k
// adds a to M(k, k) alone. HyQ (tests/data/urdf/README.md) with and without a 0.018 kg point mass
// of all-zero inertia at the origin of its left-front lower leg (the trunk_imu situation: refused
// before as "not positive definite") and an armature of 0.05 kg m^2 on its left-front knee.
TEST_CASE("HyQ imports, a zero-inertia point-mass link and an armature add exactly their M", "[urdf]") {
  const fs::path dir = test::scratch_dir("urdf_hyq");
  std::ifstream in(data_dir + "hyq.urdf");
  std::string hyq((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto plain = test::run_command(std::string(ROBOMILL_CLI) + " import-urdf " + data_dir + "hyq.urdf --tool lf_lowerleg --out " +
                                       (dir / "hyq.toml").string());
  INFO(plain.output);
  REQUIRE(plain.exit_code == 0);
  CHECK(plain.output.find("12 coordinates, 12 bodies") != std::string::npos);
  const std::string imu =
      "  <link name=\"trunk_imu\">\n    <inertial>\n      <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n      <mass value=\"0.018\"/>\n"
      "      <inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/>\n    </inertial>\n  </link>\n"
      "  <joint name=\"imu_joint\" type=\"fixed\">\n    <parent link=\"lf_lowerleg\"/>\n    <child link=\"trunk_imu\"/>\n"
      "    <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n  </joint>\n";
  hyq.insert(hyq.find("</robot>"), imu);
  std::ofstream(dir / "hyq_imu.urdf") << hyq;
  const auto with = test::run_command(std::string(ROBOMILL_CLI) + " import-urdf " + (dir / "hyq_imu.urdf").string() +
                                      " --tool lf_lowerleg --armature lf_kfe_joint=0.05 --out " + (dir / "hyq_imu.toml").string());
  INFO(with.output);
  REQUIRE(with.exit_code == 0);
  CHECK(with.output.find("12 coordinates, 13 bodies") != std::string::npos);
  Model a = load_model((dir / "hyq.toml").string()), b = load_model((dir / "hyq_imu.toml").string());
  REQUIRE(a.nq == 12);
  REQUIRE(b.nq == 12);
  const int knee = b.coordinate_index("lf_kfe_joint");
  REQUIRE(knee >= 0);
  Data da(a), db(b);
  std::mt19937 rng(3);
  for (int k = 0; k < 10; ++k) {
    const Eigen::VectorXd q = test::random_vector(rng, 12, M_PI), qd = Eigen::VectorXd::Zero(12);
    compute_dynamics(a, da, 0, q, qd, Eigen::VectorXd::Zero(a.nu));
    compute_dynamics(b, db, 0, q, qd, Eigen::VectorXd::Zero(b.nu));
    compute_outputs(a, da, 0, q, qd);
    const Eigen::MatrixXd Jp = da.output_jacobian.topRows(3);
    Eigen::MatrixXd expected = da.mass_matrix + 0.018 * Jp.transpose() * Jp;
    expected(knee, knee) += 0.05;
    CHECK(relative_gap(db.mass_matrix, expected) < 1e-12);
    CHECK(Eigen::LLT<Eigen::MatrixXd>(db.mass_matrix).info() == Eigen::Success);
  }
  fs::remove_all(dir);
}
