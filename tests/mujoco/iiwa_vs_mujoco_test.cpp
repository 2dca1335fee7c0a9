// The imported KUKA iiwa (tests/data/urdf/iiwa_simplified.urdf through robomill import-urdf into
// tests/models/iiwa_simplified.toml) against MuJoCo 2.2.2, the independent reference: its mass
// matrix, bias forces and accelerations at a few states, from MuJoCo reading the same URDF itself and from the
// hand-written MJCF that bench/bench_vs_mujoco.cpp times (tests/data/mjcf/iiwa_simplified.xml).
// Compiled only when the build finds libmujoco-dev.
#include <catch2/catch.hpp>
#include <mujoco/mujoco.h>

#include <string>

#include "core/model.hpp"
#include "core/registry.hpp"
#include "loader.hpp"

using namespace robomill;

namespace {
mjModel* load_mujoco(const std::string& path) {
  char error[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
  INFO(path << ": " << error);
  REQUIRE(m != nullptr);
  return m;
}

double relative_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

// M and f (= -qfrc_bias: Coriolis, centrifugal, gravity) of robomill and MuJoCo at `q`, `qd`.
void check_state(const Model& model, const mjModel* m, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  const int n = model.nq;
  Data data(model);
  compute_dynamics(model, data, 0.0, q, qd, Eigen::VectorXd::Zero(model.nu));
  mjData* d = mj_makeData(m);
  for (int i = 0; i < n; ++i) {
    d->qpos[i] = q[i];
    d->qvel[i] = qd[i];
  }
  mj_forward(m, d);
  Eigen::MatrixXd mass(n, n);
  mj_fullM(m, mass.data(), d->qM);
  const Eigen::VectorXd forces = -Eigen::Map<Eigen::VectorXd>(d->qfrc_bias, n);
  const Eigen::VectorXd acceleration = Eigen::Map<Eigen::VectorXd>(d->qacc, n);  // no actuator, no contact
  mj_deleteData(d);
  INFO("q = " << q.transpose() << ", qd = " << qd.transpose());
  CHECK(relative_error(data.mass_matrix, mass) < 1e-12);
  CHECK(relative_error(data.forces, forces) < 1e-12);
  // and qdd: the model's straight-line L D L^T (forward_dynamics) against MuJoCo's factorization
  REQUIRE(model.functions.forward_dynamics != nullptr);
  CHECK_FALSE(compute_forward_dynamics(model, data, 0.0, q, qd, Eigen::VectorXd::Zero(model.nu)));
  CHECK(relative_error(data.acceleration, acceleration) < 1e-12);
  CHECK(forces.cwiseAbs().maxCoeff() > 1.0);  // gravity and rates at work: not a comparison of zeros
}
}  // namespace

TEST_CASE("the imported iiwa's M, f and qdd equal MuJoCo's", "[mujoco][urdf]") {
  const std::string source = ROBOMILL_SOURCE_DIR;
  const Model model =
      load_model_library(compile_model_file(source + "/tests/models/iiwa_simplified.toml").library);
  REQUIRE(model.nq == 7);
  for (const std::string file : {"/tests/data/urdf/iiwa_simplified.urdf", "/tests/data/mjcf/iiwa_simplified.xml"}) {
    INFO(file);
    mjModel* m = load_mujoco(source + file);
    REQUIRE(m->nv == 7);
    Eigen::VectorXd q(7), qd(7);
    check_state(model, m, Eigen::VectorXd::Constant(7, 0.5), Eigen::VectorXd::Constant(7, 0.5));
    q << 0.3, -0.8, 1.2, 1.9, -2.4, 0.7, -1.1;
    qd << 1.0, -2.0, 0.5, 1.5, -0.3, 2.2, -1.7;
    check_state(model, m, q, qd);
    q << -2.9, 2.0, -0.1, -1.6, 2.8, -2.0, 3.0;
    qd << -0.4, 0.9, -1.9, 0.2, 1.1, -2.5, 0.6;
    check_state(model, m, q, qd);
    mj_deleteModel(m);
  }
}

TEST_CASE("the rigid 3R arm's M, f and qdd equal MuJoCo's", "[mujoco]") {
  Model model = load_model("planar3r_rigid");
  set_parameter(model, "g_plane", 9.81);  // as tests/data/mjcf/planar3r_rigid.xml
  set_parameter(model, "Kb", 0.0);        // no back-EMF: MuJoCo would need it as joint damping
  mjModel* m = load_mujoco(std::string(ROBOMILL_SOURCE_DIR) + "/tests/data/mjcf/planar3r_rigid.xml");
  REQUIRE(m->nv == 3);
  Eigen::VectorXd q(3), qd(3);
  q << -0.72, 1.57, -2.42;
  qd << 0.4, -1.3, 2.0;
  check_state(model, m, q, qd);
  q << 2.5, -0.3, 1.1;
  qd << -1.8, 0.6, -0.2;
  check_state(model, m, q, qd);
  mj_deleteModel(m);
}
