// The generated equations of motion, compiled into this test, against independent references.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/model.hpp"
#include "core/registry.hpp"
#include "loader.hpp"
#include "test_support.hpp"

using namespace robomill;

namespace {
double relative_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1e-300, b.cwiseAbs().maxCoeff());
}
}  // namespace

// Reference: the textbook pendulum, m L^2 qdd = -m g L sin(q) + torque.
TEST_CASE("pendulum: generated M and f equal the closed form at 100 random states", "[mechanics]") {
  Model model = load_model("pendulum");
  set_parameter(model, "L", 0.8);
  set_parameter(model, "m", 2.5);
  const double L = 0.8, m = 2.5, g = 9.81;
  Data data(model);
  std::mt19937 rng(1);
  for (int k = 0; k < 100; ++k) {
    const Eigen::VectorXd q = test::random_vector(rng, 1, M_PI), qd = test::random_vector(rng, 1, 5),
                          u = test::random_vector(rng, 1, 10);
    compute_dynamics(model, data, 0, q, qd, u);
    REQUIRE(data.mass_matrix(0, 0) == Approx(m * L * L).epsilon(1e-12));
    REQUIRE(data.forces[0] == Approx(-m * g * L * std::sin(q[0]) + u[0]).epsilon(1e-12).margin(1e-12));
  }
}

// Reference: the double pendulum in absolute angles (Goldstein, Classical Mechanics), mapped to the
// model's relative angles phi = T theta, T = [[1, 0], [1, 1]]: M = T' Ma T, f = T' fa + u.
TEST_CASE("double pendulum: generated M and f equal the closed form at 100 random states", "[mechanics]") {
  Model model = load_model("double_pendulum");
  const double L1 = 1.0, L2 = 0.7, m1 = 1.5, m2 = 0.8, g = 9.81;
  Data data(model);
  std::mt19937 rng(2);
  Eigen::Matrix2d T;
  T << 1, 0, 1, 1;
  for (int k = 0; k < 100; ++k) {
    const Eigen::VectorXd q = test::random_vector(rng, 2, M_PI), qd = test::random_vector(rng, 2, 4),
                          u = test::random_vector(rng, 2, 10);
    compute_dynamics(model, data, 0, q, qd, u);
    const Eigen::Vector2d phi = T * q, phid = T * qd;
    const double c = std::cos(phi[0] - phi[1]), s = std::sin(phi[0] - phi[1]);
    Eigen::Matrix2d Ma;
    Ma << (m1 + m2) * L1 * L1, m2 * L1 * L2 * c, m2 * L1 * L2 * c, m2 * L2 * L2;
    Eigen::Vector2d fa(-m2 * L1 * L2 * s * phid[1] * phid[1] - (m1 + m2) * g * L1 * std::sin(phi[0]),
                       m2 * L1 * L2 * s * phid[0] * phid[0] - m2 * g * L2 * std::sin(phi[1]));
    const Eigen::MatrixXd M = T.transpose() * Ma * T;
    const Eigen::VectorXd f = T.transpose() * fa + u;
    REQUIRE(relative_error(data.mass_matrix, M) < 1e-12);
    REQUIRE(relative_error(data.forces, f) < 1e-12);
  }
}

// Reference: a mass matrix is a kinetic energy's Hessian, symmetric positive definite; and
// T = qd' M qd / 2 when the model has no explicit time dependence.
TEST_CASE("every shipped model: M symmetric positive definite, T = qd'M qd/2", "[mechanics]") {
  std::mt19937 rng(3);
  for (const auto& name : shipped_model_names()) {
    Model model = load_model(name);
    Data data(model);
    for (int k = 0; k < 20; ++k) {
      Eigen::VectorXd q = model.initial_q + test::random_vector(rng, model.nq, 0.3);
      const Eigen::VectorXd qd = test::random_vector(rng, model.nq, 1.0), u = Eigen::VectorXd::Zero(model.nu);
      compute_dynamics(model, data, 0, q, qd, u);
      compute_energy(model, data, 0, q, qd);
      INFO(name);
      REQUIRE((data.mass_matrix - data.mass_matrix.transpose()).cwiseAbs().maxCoeff() <=
              1e-14 * data.mass_matrix.cwiseAbs().maxCoeff());
      Eigen::LLT<Eigen::MatrixXd> llt(data.mass_matrix);
      REQUIRE(llt.info() == Eigen::Success);
      REQUIRE(data.kinetic_energy == Approx(0.5 * qd.dot(data.mass_matrix * qd)).epsilon(1e-11));
    }
  }
}

// Reference: central finite differences of the generated M and f (second method).
TEST_CASE("every shipped model: generated Jacobians equal central finite differences", "[mechanics]") {
  std::mt19937 rng(4);
  for (const auto& name : shipped_model_names()) {
    Model model = load_model(name);
    Data data(model), probe(model);
    const int n = model.nq;
    for (int k = 0; k < 5; ++k) {
      const Eigen::VectorXd q = model.initial_q + test::random_vector(rng, n, 0.3);
      const Eigen::VectorXd qd = test::random_vector(rng, n, 1.0), qdd = test::random_vector(rng, n, 2.0);
      const Eigen::VectorXd u = test::random_vector(rng, model.nu, 5.0);
      compute_jacobians(model, data, 0.1, q, qd, qdd, u);
      compute_outputs(model, data, 0.1, q, qd);
      Eigen::MatrixXd dfdq(n, n), dfdqd(n, n), dMqdd(n, n), dfdu(n, model.nu), dpos(3 * model.nout, n);
      for (int j = 0; j < n; ++j) {
        const double h = 1e-6 * std::max(1.0, std::abs(q[j]));
        Eigen::VectorXd qp = q, qm = q, qdp = qd, qdm = qd;
        qp[j] += h;
        qm[j] -= h;
        compute_dynamics(model, probe, 0.1, qp, qd, u);
        const Eigen::VectorXd fp = probe.forces, Mp = probe.mass_matrix * qdd;
        compute_outputs(model, probe, 0.1, qp, qd);
        const Eigen::MatrixXd pp = probe.output_position;
        compute_dynamics(model, probe, 0.1, qm, qd, u);
        dfdq.col(j) = (fp - probe.forces) / (2 * h);
        dMqdd.col(j) = (Mp - probe.mass_matrix * qdd) / (2 * h);
        compute_outputs(model, probe, 0.1, qm, qd);
        dpos.col(j) = Eigen::Map<const Eigen::VectorXd>(Eigen::MatrixXd(pp - probe.output_position).data(), 3 * model.nout) / (2 * h);
        qdp[j] += h;
        qdm[j] -= h;
        compute_dynamics(model, probe, 0.1, q, qdp, u);
        const Eigen::VectorXd fdp = probe.forces;
        compute_dynamics(model, probe, 0.1, q, qdm, u);
        dfdqd.col(j) = (fdp - probe.forces) / (2 * h);
      }
      for (int m = 0; m < model.nu; ++m) {
        Eigen::VectorXd up = u, um = u;
        up[m] += 1e-4;
        um[m] -= 1e-4;
        compute_dynamics(model, probe, 0.1, q, qd, up);
        const Eigen::VectorXd fp = probe.forces;
        compute_dynamics(model, probe, 0.1, q, qd, um);
        dfdu.col(m) = (fp - probe.forces) / 2e-4;
      }
      INFO(name);
      // 1e-6 relative, plus the round-off of a central difference of f: eps |f| / h (stiff beams
      // have elastic forces far larger than their derivatives in the rates).
      compute_dynamics(model, probe, 0.1, q, qd, u);
      const double roundoff = 1e2 * 2.2e-16 * std::max(probe.forces.cwiseAbs().maxCoeff(),
                                                       (probe.mass_matrix * qdd).cwiseAbs().maxCoeff()) / 1e-6;
      auto close = [roundoff](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
        const double scale = std::max(1.0, b.cwiseAbs().maxCoeff());
        return (a - b).cwiseAbs().maxCoeff() <= 1e-6 * scale + roundoff;
      };
      REQUIRE(close(data.dforces_dq, dfdq));
      REQUIRE(close(data.dforces_dqd, dfdqd));
      REQUIRE(close(data.dMqdd_dq, dMqdd));
      if (model.nu) REQUIRE(close(data.dforces_du, dfdu));
      for (int o = 0; o < model.nout; ++o) {
        REQUIRE(close(data.output_jacobian.block(0, n * o, 3, n), dpos.block(3 * o, 0, 3, n)));
        // the output velocity is the Jacobian times the rates (no explicit time dependence here)
        REQUIRE(close(data.output_velocity.col(o), data.output_jacobian.block(0, n * o, 3, n) * qd));
      }
    }
  }
}

// Reference: the body-by-body formulation (d'Alembert with every body's and beam element's partial
// velocities for all coordinates, the generator's former method), generated from the same model
// file with --formulation body-partials and compiled at -O0: a second derivation of the same
// equations. Gravity (in and out of the plane) and the tool-point spring are switched on so that
// every term is exercised; spatial6r_rigid adds 3D joints, products of inertia and an off-axis
// centre of mass; kr500_rigid a 6-axis robot whose composite inertias the recursive pass carries
// in their rigid form (mass, first moment, rotational inertia), the body-partials one never forms.
// Tolerance: 1e-12 of the largest entry of each quantity.
TEST_CASE("the recursive formulation equals the body-partials one at 100 random states", "[mechanics][recursive]") {
  const auto cache = test::scratch_dir("recursive_equality");
  ::setenv("ROBOMILL_CACHE", cache.c_str(), 1);
  const std::string source(ROBOMILL_SOURCE_DIR);
  // The shipped models (compiled into this test by the build) and a model file (compiled here).
  for (const std::string file : {"models/planar3r_rigid.toml", "models/planar3r_flexible.toml",
                                 "models/cantilever_beam.toml", "tests/models/spatial6r_rigid.toml",
                                 "models/kr500_rigid.toml"}) {
    INFO(file);
    const std::string path = source + "/" + file;
    const std::string shipped = std::filesystem::path(file).stem().string();
    Model now = file.rfind("models/", 0) == 0 ? load_model(shipped) : load_model(path);
    Model reference = load_model_library(
        compile_model_file(path, false, {gen::Formulation::body_partials, false}).library);
    for (const auto& [name, value] : {std::pair<const char*, double>{"g", 9.81}, {"g_plane", 3.0}, {"Kr", 1e5}, {"Cr", 40.0}})
      if (now.parameter_index(name) >= 0) {
        set_parameter(now, name, value);
        set_parameter(reference, name, value);
      }
    const int n = now.nq;
    REQUIRE(reference.nq == n);
    Data a(now), b(reference);
    std::mt19937 rng(11);
    double worst = 0;
    for (int trial = 0; trial < 100; ++trial) {
      const Eigen::VectorXd q = now.initial_q + test::random_vector(rng, n, 0.3);
      const Eigen::VectorXd qd = test::random_vector(rng, n, 1.0), qdd = test::random_vector(rng, n, 2.0);
      const Eigen::VectorXd u = test::random_vector(rng, now.nu, 5.0);
      for (Data* d : {&a, &b}) {
        const Model& m = d == &a ? now : reference;
        compute_dynamics(m, *d, 0.3, q, qd, u);
        compute_jacobians(m, *d, 0.3, q, qd, qdd, u);
        compute_energy(m, *d, 0.3, q, qd);
        compute_outputs(m, *d, 0.3, q, qd);
      }
      const std::vector<std::pair<const Eigen::MatrixXd*, const Eigen::MatrixXd*>> pairs = {
          {&a.mass_matrix, &b.mass_matrix}, {&a.dforces_dq, &b.dforces_dq}, {&a.dforces_dqd, &b.dforces_dqd},
          {&a.dMqdd_dq, &b.dMqdd_dq}, {&a.dforces_du, &b.dforces_du}, {&a.output_position, &b.output_position},
          {&a.output_rotation, &b.output_rotation}, {&a.output_velocity, &b.output_velocity},
          {&a.output_angular_velocity, &b.output_angular_velocity}, {&a.output_jacobian, &b.output_jacobian}};
      for (const auto& [x, y] : pairs)
        if (y->size() > 0) worst = std::max(worst, relative_error(*x, *y));
      worst = std::max(worst, relative_error(a.forces, b.forces));
      const double energy = std::abs(b.kinetic_energy) + std::abs(b.potential_energy);
      worst = std::max(worst, (std::abs(a.kinetic_energy - b.kinetic_energy) +
                               std::abs(a.potential_energy - b.potential_energy)) / energy);
    }
    CHECK(worst < 1e-12);
    WARN(file << ": largest relative difference " << worst);
  }
  ::unsetenv("ROBOMILL_CACHE");
  std::filesystem::remove_all(cache);
}

// Reference: the separate entry points. The fused one (one pass: the symbolic Jacobians' code up to
// 8 coordinates, the tangent code's first column up to 100) must give the same numbers bit for bit
// up to operation order. Central differences (above 100) have none: their 4n evaluations are all
// at shifted states, so a pass at the state itself has nothing to share.
TEST_CASE("the fused entry point equals dynamics and jacobians", "[mechanics]") {
  for (const std::string name : {"planar3r_rigid", "cantilever_beam", "planar3r_flexible", "m20ia_joint_compliant"}) {
    INFO(name);
    Model model = load_model(name);
    CHECK((model.functions.dynamics_and_jacobians != nullptr) == (model.nq <= 100));
    Data a(model), b(model);
    std::mt19937 rng(5);
    const Eigen::VectorXd q = model.initial_q + test::random_vector(rng, model.nq, 0.3);
    const Eigen::VectorXd qd = test::random_vector(rng, model.nq, 1.0), qdd = test::random_vector(rng, model.nq, 2.0);
    const Eigen::VectorXd u = test::random_vector(rng, model.nu, 5.0);
    compute_dynamics_and_jacobians(model, a, 0.1, q, qd, qdd, u);
    compute_dynamics(model, b, 0.1, q, qd, u);
    compute_jacobians(model, b, 0.1, q, qd, qdd, u);
    CHECK(relative_error(a.mass_matrix, b.mass_matrix) < 1e-14);
    CHECK(relative_error(a.forces, b.forces) < 1e-14);
    CHECK(relative_error(a.dforces_dq, b.dforces_dq) < 1e-14);
    CHECK(relative_error(a.dforces_dqd, b.dforces_dqd) < 1e-14);
    CHECK(relative_error(a.dMqdd_dq, b.dMqdd_dq) < 1e-14);
    CHECK(relative_error(a.dforces_du, b.dforces_du) < 1e-14);
  }
}

// Reference: the mass matrix of dynamics() (the composite-body pass) times qdd. The Newton
// residual's M qdd comes from a pass of its own (Newton-Euler with the accelerations alone), so a
// term of the inertia left out of either shows here. Every shipped model with the entry and a
// spatial arm with 3D joints and products of inertia (compiled here); 1e-12 of the largest entry.
TEST_CASE("M qdd without M equals the mass matrix times qdd at 100 random states", "[mechanics][recursive]") {
  const auto cache = test::scratch_dir("mass_times_acceleration");
  ::setenv("ROBOMILL_CACHE", cache.c_str(), 1);
  std::vector<Model> models;
  for (const auto& name : shipped_model_names()) models.push_back(load_model(name));
  models.push_back(load_model(std::string(ROBOMILL_SOURCE_DIR) + "/tests/models/spatial6r_rigid.toml"));
  int with_entry = 0;
  for (const Model& model : models) {
    INFO(model.name);
    // written where it costs less than M + f and the product: every model above a few coordinates
    if (model.nq >= 12) CHECK(model.functions.mass_times_acceleration != nullptr);
    if (!model.functions.mass_times_acceleration) continue;
    ++with_entry;
    Data a(model), b(model);
    std::mt19937 rng(17);
    double worst = 0, worst_f = 0;
    for (int trial = 0; trial < 100; ++trial) {
      const Eigen::VectorXd q = model.initial_q + test::random_vector(rng, model.nq, 0.3);
      const Eigen::VectorXd qd = test::random_vector(rng, model.nq, 1.0), qdd = test::random_vector(rng, model.nq, 2.0);
      const Eigen::VectorXd u = test::random_vector(rng, model.nu, 5.0);
      CHECK_FALSE(compute_mass_times_acceleration(model, a, 0.2, q, qd, qdd, u));
      compute_dynamics(model, b, 0.2, q, qd, u);
      const Eigen::VectorXd product = b.mass_matrix * qdd;
      worst = std::max(worst, relative_error(a.mass_times_acceleration, product));
      worst_f = std::max(worst_f, relative_error(a.forces, b.forces));
    }
    CHECK(worst < 1e-12);
    CHECK(worst_f < 1e-14);
  }
  CHECK(with_entry >= 3);
  ::unsetenv("ROBOMILL_CACHE");
  std::filesystem::remove_all(cache);
}

namespace {
// A 1-DOF arm about z, gravity -y: a mass m at distance l, a disc's central inertia (Izz/2, Izz/2, Izz), an
// armature `armature`; `rotor` adds a body of mass 0 on a frame turning at N q about the same
// axis (a rotor behind a gear of ratio N, on the base) with a disc's inertia [J/2, J/2, J].
std::string arm_1dof(const std::string& armature, bool rotor) {
  return std::string("name = \"arm1\"\ngravity = [0, \"-g\", 0]\ninputs = [\"tau\"]\n[parameters]\n"
                     "m = 2.0\nl = 0.4\nIzz = 0.03\ng = 9.81\nN = 50.0\nJ = 1e-4\nJa = 0.25\n"
                     "[[coordinates]]\nname = \"q\"\ninitial = 0.0\n") +
         (armature.empty() ? "" : "armature = \"" + armature + "\"\n") +
         "[[frames]]\nname = \"arm\"\ntransform = \"rotz(q) * disp(0, -l, 0)\"\n"
         "[[bodies]]\nname = \"arm\"\nframe = \"arm\"\nmass = \"m\"\ninertia = [\"Izz/2\", \"Izz/2\", \"Izz\"]\n" +
         (rotor ? "[[frames]]\nname = \"rotor\"\ntransform = \"rotz(N*q)\"\n"
                  "[[bodies]]\nname = \"rotor\"\nframe = \"rotor\"\nmass = 0\ninertia = [\"J/2\", \"J/2\", \"J\"]\n"
                : "") +
         "[[efforts]]\ntype = \"generalized_force\"\ncoordinate = \"q\"\nvalue = \"tau\"\n";
}
Model compile_text(const std::filesystem::path& dir, const std::string& name, const std::string& text,
                   gen::Formulation formulation = gen::Formulation::recursive) {
  const auto file = dir / (name + ".toml");
  std::ofstream(file) << text;
  return load_model_library(compile_model_file(file.string(), false, {formulation, false}).library);
}
}  // namespace

// Reference: the closed form of a 1-DOF arm, M = m l^2 + Izz + armature, f = -m g l sin q + tau,
// and its small-oscillation frequency about the hanging pose w^2 = m g l / M; a rotor of inertia J
// behind a gear of ratio N reflects N^2 J, so a mass-0 rotor body and armature = N^2 J give the
// same M and f. Both formulations, and the M qdd pass of the Newton residual (no M) against M qdd.
TEST_CASE("armature: a 1-DOF arm's M = m l^2 + I + armature, its frequency, and a mass-0 rotor body equal to it",
          "[mechanics][armature]") {
  const auto dir = test::scratch_dir("armature");
  ::setenv("ROBOMILL_CACHE", (dir / "cache").c_str(), 1);
  const double m = 2.0, l = 0.4, Izz = 0.03, g = 9.81, N = 50.0, J = 1e-4, Ja = 0.25;
  Model plain = compile_text(dir, "plain", arm_1dof("", false));
  Model armature = compile_text(dir, "armature", arm_1dof("Ja", false));
  Model armature_bp = compile_text(dir, "armature_bp", arm_1dof("Ja", false), gen::Formulation::body_partials);
  Model rotor = compile_text(dir, "rotor", arm_1dof("", true));
  Model reflected = compile_text(dir, "reflected", arm_1dof("N^2*J", false));
  std::mt19937 rng(7);
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd q = test::random_vector(rng, 1, M_PI), qd = test::random_vector(rng, 1, 3.0),
                          qdd = test::random_vector(rng, 1, 5.0), u = test::random_vector(rng, 1, 2.0);
    for (Model* model : {&plain, &armature, &armature_bp, &rotor, &reflected}) {
      const double extra = model == &plain ? 0 : (model == &armature || model == &armature_bp) ? Ja : N * N * J;
      Data d(*model);
      compute_dynamics(*model, d, 0, q, qd, u);
      CHECK(d.mass_matrix(0, 0) == Approx(m * l * l + Izz + extra).epsilon(1e-14));
      CHECK(d.forces[0] == Approx(-m * g * l * std::sin(q[0]) + u[0]).epsilon(1e-13).margin(1e-13));
      compute_energy(*model, d, 0, q, qd);
      CHECK(d.kinetic_energy == Approx(0.5 * (m * l * l + Izz + extra) * qd[0] * qd[0]).epsilon(1e-13));
      const Eigen::VectorXd Mqdd = d.mass_matrix * qdd;
      compute_mass_times_acceleration(*model, d, 0, q, qd, qdd, u);
      CHECK(d.mass_times_acceleration[0] == Approx(Mqdd[0]).epsilon(1e-13));
      // w^2 = -(df/dq) / M at the hanging pose q = 0
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
      compute_dynamics(*model, d, 0, zero, zero, zero);
      compute_jacobians(*model, d, 0, zero, zero, zero, zero);
      CHECK(-d.dforces_dq(0, 0) / d.mass_matrix(0, 0) == Approx(m * g * l / (m * l * l + Izz + extra)).epsilon(1e-13));
    }
  }
  ::unsetenv("ROBOMILL_CACHE");
  std::filesystem::remove_all(dir);
}

// Reference: M positive definite iff Cholesky succeeds. What leaves M singular is refused at the
// coordinate's line, what only looks like it (a rotor of mass 0 with an inertia about the axis)
// is accepted; a rotor's inertia about its axis alone breaks the triangle inequality.
TEST_CASE("mass-0 bodies: accepted where M stays positive definite, refused with FILE:LINE where not",
          "[mechanics][armature]") {
  const auto dir = test::scratch_dir("mass_zero");
  std::filesystem::create_directories(dir / "out");
  auto generate = [&](const std::string& text) {
    std::ofstream(dir / "m.toml") << text;
    return test::run_command(std::string(ROBOMILL_GEN) + " " + (dir / "m.toml").string() + " --out " + (dir / "out").string());
  };
  const std::string head = "name = \"m0\"\ngravity = [0, 0, 0]\n[parameters]\nJ = 0.01\n[[coordinates]]\nname = \"q\"\n"
                           "[[frames]]\nname = \"r\"\ntransform = \"rotz(q)\"\n[[bodies]]\nname = \"r\"\nframe = \"r\"\nmass = 0\n";
  auto r = generate(head + "inertia = [\"J/2\", \"J/2\", \"J\"]\n");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  r = generate(head + "inertia = [\"J\", \"J\", 0]\n");  // a rod along z: no inertia about its own axis
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("m.toml:5: the mass matrix is singular at the initial state: coordinate 'q' moves no mass or inertia") !=
        std::string::npos);
  r = generate(head + "inertia = [0, 0, \"J\"]\n");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("violates the triangle inequality") != std::string::npos);
  CHECK(r.output.find("armature") != std::string::npos);
  r = generate(head + "inertia = [\"J\", \"J\", 0]\narmature = 1\n");  // armature belongs to the coordinate
  CHECK(r.exit_code == 2);
  // a rod along z (0 about its axis) turned by q0 about z and q1 about y: M = diag(J sin^2 q1, J),
  // singular where the rod lies along q0's axis
  auto rod = [](double q1) {
    return "name = \"rod\"\ngravity = [0, 0, 0]\n[parameters]\nJ = 0.01\n[[coordinates]]\nname = \"q0\"\n"
           "[[coordinates]]\nname = \"q1\"\ninitial = " + std::to_string(q1) + "\n[[frames]]\nname = \"r\"\n"
           "transform = \"rotz(q0) * roty(q1)\"\n[[bodies]]\nname = \"r\"\nframe = \"r\"\nmass = 0\ninertia = [\"J\", \"J\", 0]\n";
  };
  r = generate(rod(0.0));
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("m.toml:5: the mass matrix is singular at the initial state: coordinate 'q0' moves no mass or inertia") !=
        std::string::npos);
  r = generate(rod(0.5));
  CHECK(r.exit_code == 0);
  r = generate("name = \"m0\"\ngravity = [0, 0, 0]\n[parameters]\nJ = 0.01\n[[coordinates]]\nname = \"q\"\narmature = \"J\"\n"
               "[[frames]]\nname = \"r\"\ntransform = \"rotz(q)\"\n[[bodies]]\nname = \"r\"\nframe = \"r\"\nmass = 0\n");
  CHECK(r.exit_code == 0);  // an armature alone makes M positive definite
  r = generate("name = \"m0\"\ngravity = [0, 0, 0]\n[parameters]\nJ = 0.01\n[[coordinates]]\nname = \"q\"\narmature = \"-J\"\n"
               "[[frames]]\nname = \"r\"\ntransform = \"rotz(q)\"\n[[bodies]]\nname = \"r\"\nframe = \"r\"\nmass = 1\n");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("m.toml:7: coordinate 'q' armature = -0.01 must not be negative") != std::string::npos);
  r = generate("name = \"m0\"\ngravity = [0, 0, 0]\n[[coordinates]]\nname = \"q\"\narmature = \"q^2\"\n"
               "[[frames]]\nname = \"r\"\ntransform = \"rotz(q)\"\n[[bodies]]\nname = \"r\"\nframe = \"r\"\nmass = 1\n");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("must be an expression of the parameters") != std::string::npos);
  std::filesystem::remove_all(dir);
}
