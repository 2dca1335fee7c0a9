// Co-rotational beams in generated models, against the beam references (one-element FEM closed
// forms and the exact static cantilever).
#include <catch2/catch.hpp>
#include <Eigen/Eigenvalues>
#include <cmath>

#include <cstdlib>
#include <filesystem>
#include <unistd.h>

#include "core/registry.hpp"
#include "test_support.hpp"

using namespace robomill;

namespace {
struct Linear {
  Eigen::MatrixXd M, K;
};
// Linearized about the undeformed state: K = -(df/dq - d(M qdd)/dq) at rest.
Linear linearize_at_rest(const Model& model) {
  Data d(model);
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(model.nq), u = Eigen::VectorXd::Zero(model.nu);
  compute_dynamics(model, d, 0, z, z, u);
  compute_jacobians(model, d, 0, z, z, z, u);
  return {d.mass_matrix, -(d.dforces_dq - d.dMqdd_dq)};
}
}  // namespace

// Reference: one 2-node Euler–Bernoulli element, clamped-free, consistent mass: omega L^2
// sqrt(rho A / E I) = 3.53273 and 34.8069 (continuum 3.51602: the first is 0.48 % above); axial
// omega = sqrt(3) sqrt(E/rho) / L.
TEST_CASE("cantilever_beam: one-element natural frequencies equal the FEM closed forms", "[beams]") {
  const Model model = load_model("cantilever_beam");
  const Linear lin = linearize_at_rest(model);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (lin.K + lin.K.transpose()), lin.M);
  REQUIRE(eig.info() == Eigen::Success);
  const Eigen::VectorXd omega = eig.eigenvalues().cwiseSqrt();
  const double E = 2.1e11, rho = 7800, A = 0.015, I = 2.8125e-5, L = 1.0;
  const double scale = L * L * std::sqrt(rho * A / (E * I));
  // sorted: bending y, bending z (equal sections), torsion, bending 2 (twice), axial
  REQUIRE(omega[0] * scale == Approx(3.53273).epsilon(1e-5));
  REQUIRE(omega[1] * scale == Approx(3.53273).epsilon(1e-5));
  REQUIRE(omega[0] * scale / 3.51602 - 1 == Approx(0.00475).margin(0.0002));
  REQUIRE(omega[3] * scale == Approx(34.8069).epsilon(1e-5));
  REQUIRE(omega[5] == Approx(std::sqrt(3.0) * std::sqrt(E / rho) / L).epsilon(1e-9));
}

// Reference: static tip load P on a cantilever, deflection P L^3 / (3 E I) and rotation
// P L^2 / (2 E I), exact for the cubic element.
TEST_CASE("cantilever_beam: static tip deflection and rotation under a tip load", "[beams]") {
  const Model model = load_model("cantilever_beam");
  const Linear lin = linearize_at_rest(model);
  Data d(model);
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(model.nq);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(model.nu);
  const double P = 1000.0;
  u[model.input_index("Fy")] = P;
  compute_dynamics(model, d, 0, z, z, u);
  const Eigen::VectorXd x = lin.K.ldlt().solve(d.forces);
  const double E = 2.1e11, I = 2.8125e-5, L = 1.0;
  REQUIRE(x[model.coordinate_index("u2")] == Approx(P * L * L * L / (3 * E * I)).epsilon(1e-10));
  REQUIRE(x[model.coordinate_index("u6")] == Approx(P * L * L / (2 * E * I)).epsilon(1e-10));
}

// Reference: Euler–Bernoulli continuum 3.51602 (Blevins) for the limit, and for each mesh the
// first frequency of n assembled consistent-mass elements (an independent assembly of the element
// matrices: 3.51772 for n = 2, 3.51613 for n = 4, 3.5160226 for n = 8). The refined models are model files outside
// models/, so they also exercise `robomill compile`.
TEST_CASE("cantilever: the first bending frequency converges monotonically with elements = 1, 2, 4, 8", "[beams]") {
  const std::string cache = robomill::test::scratch_dir("beams_cache").string();
  ::setenv("ROBOMILL_CACHE", cache.c_str(), 1);
  const double E = 2.1e11, rho = 7800, A = 0.015, I = 2.8125e-5, L = 1.0;
  const double scale = L * L * std::sqrt(rho * A / (E * I));
  std::vector<double> first;
  for (const std::string file : {"", "cases/validation/cantilever_2_elements.toml", "cases/validation/cantilever_4_elements.toml",
                                 "cases/validation/cantilever_8_elements.toml"}) {
    const Model model = file.empty() ? load_model("cantilever_beam") : load_model(std::string(ROBOMILL_SOURCE_DIR) + "/" + file);
    const Linear lin = linearize_at_rest(model);
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (lin.K + lin.K.transpose()), lin.M);
    first.push_back(std::sqrt(eig.eigenvalues()[0]) * scale);
  }
  ::unsetenv("ROBOMILL_CACHE");
  std::filesystem::remove_all(cache);
  REQUIRE(first[0] == Approx(3.53273).epsilon(1e-5));
  REQUIRE(first[1] == Approx(3.51772).epsilon(1e-5));
  REQUIRE(first[2] == Approx(3.51613).epsilon(1e-5));
  REQUIRE(first[0] > first[1]);
  REQUIRE(first[1] > first[2]);
  REQUIRE(first[3] == Approx(3.5160226).epsilon(1e-6));
  REQUIRE(first[2] > first[3]);
  REQUIRE(first[3] > 3.5160153);  // the continuum, 3.51601527
}
