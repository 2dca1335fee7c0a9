// Normal modes against closed forms: the 2-DOF chain's characteristic equation
//   m1 m2 ω⁴ − (m1 k2 + m2 (k1 + k2)) ω² + k1 k2 = 0  (Rao, Mechanical Vibrations, §5.3),
// its mode-shape ratio x2/x1 = (k1 + k2 − ω² m1)/k2, mass orthogonality ΦᵀMΦ = I,
// ΦᵀKΦ = diag(ω²) (ibid. §6.10), and the pendulum's √(g/L).
#include "linear/modes.hpp"

#include <catch2/catch.hpp>

#include <cmath>

#include "core/error.hpp"
#include "core/registry.hpp"
#include "test_models.hpp"

using namespace robomill;

TEST_CASE("modes: 2-DOF chain frequencies, shapes and orthogonality", "[linear]") {
  Model model = make_model(test_models::chain2::desc());
  Data data(model);
  LinearSystem lin(model, {});
  linearize(model, data, lin, Eigen::VectorXd::Zero(2), Eigen::VectorXd(0));
  Modes modes(lin);
  compute_modes(lin, modes);
  CHECK(modes.warnings.empty());

  const double m1 = 2, m2 = 1, k1 = 3000, k2 = 1000;
  const double a = m1 * m2, b = -(m1 * k2 + m2 * (k1 + k2)), c = k1 * k2;
  const double w2[2] = {(-b - std::sqrt(b * b - 4 * a * c)) / (2 * a),
                        (-b + std::sqrt(b * b - 4 * a * c)) / (2 * a)};
  for (int r = 0; r < 2; ++r) {
    CHECK(modes.eigenvalues(r) == Approx(w2[r]).epsilon(1e-12));
    CHECK(modes.frequencies_hz(r) == Approx(std::sqrt(w2[r]) / (2 * M_PI)).epsilon(1e-12));
    const Eigen::VectorXd phi = modes.shapes.col(r);
    CHECK(phi(1) / phi(0) == Approx((k1 + k2 - w2[r] * m1) / k2).epsilon(1e-10));
  }
  const Eigen::MatrixXd PtMP = modes.shapes.transpose() * lin.M * modes.shapes;
  const Eigen::MatrixXd PtKP = modes.shapes.transpose() * lin.K * modes.shapes;
  CHECK((PtMP - Eigen::MatrixXd::Identity(2, 2)).norm() == Approx(0).margin(1e-12));
  CHECK(PtKP(0, 0) == Approx(w2[0]).epsilon(1e-12));
  CHECK(PtKP(1, 1) == Approx(w2[1]).epsilon(1e-12));
  CHECK(PtKP(0, 1) == Approx(0).margin(1e-9 * w2[1]));
}

TEST_CASE("modes: clamped chain and parameter changes", "[linear]") {
  // x1 held: ω = √(k2/m2). With k2 changed through the parameter interface, the new value.
  Model model = make_model(test_models::chain2::desc());
  set_parameter(model, "k2", 2500.0);
  Data data(model);
  LinearSystem lin(model, {"x1"});
  linearize(model, data, lin, Eigen::VectorXd::Zero(2), Eigen::VectorXd(0));
  Modes modes(lin);
  compute_modes(lin, modes);
  REQUIRE(modes.frequencies_hz.size() == 1);
  CHECK(modes.frequencies_hz(0) == Approx(std::sqrt(2500.0 / 1.0) / (2 * M_PI)).epsilon(1e-14));
  CHECK(modes.shapes(0, 0) == Approx(1.0));  // mass-normalized with m2 = 1
}

TEST_CASE("modes: pendulum, stable and inverted", "[linear]") {
  // Small oscillations about θ = 0: ω = √(g/L). Inverted (θ = π): ω² = −g/L, an unstable
  // direction, reported as a negative frequency with a warning.
  Model model = make_model(test_models::pendulum::desc());
  Data data(model);
  LinearSystem lin(model, {});
  Modes modes(lin);
  const double L = 0.8, g = 9.81;
  Eigen::VectorXd q(1), u = Eigen::VectorXd::Zero(1);
  q << 0.0;
  linearize(model, data, lin, q, u);
  compute_modes(lin, modes);
  CHECK(modes.frequencies_hz(0) == Approx(std::sqrt(g / L) / (2 * M_PI)).epsilon(1e-14));
  CHECK(modes.warnings.empty());
  q << M_PI;
  linearize(model, data, lin, q, u);
  compute_modes(lin, modes);
  CHECK(modes.eigenvalues(0) == Approx(-g / L).epsilon(1e-12));
  CHECK(modes.frequencies_hz(0) == Approx(-std::sqrt(g / L) / (2 * M_PI)).epsilon(1e-12));
  CHECK(modes.warnings.size() == 1);
}

TEST_CASE("modes: an asymmetric stiffness is symmetrized with a warning", "[linear]") {
  // A circulatory term (follower-type force) k_c on top of the chain: K + [0, kc; −kc, 0]. Its
  // symmetric part is the chain's K, so the modes are the chain's (closed form above).
  Model model = make_model(test_models::chain2::desc());
  Data data(model);
  LinearSystem lin(model, {});
  linearize(model, data, lin, Eigen::VectorXd::Zero(2), Eigen::VectorXd(0));
  Modes reference(lin);
  compute_modes(lin, reference);
  lin.K(0, 1) += 300.0;
  lin.K(1, 0) -= 300.0;
  Modes modes(lin);
  compute_modes(lin, modes);
  REQUIRE(modes.warnings.size() == 1);
  CHECK(modes.stiffness_asymmetry > 0.1);
  CHECK((modes.eigenvalues - reference.eigenvalues).norm() ==
        Approx(0).margin(1e-10 * reference.eigenvalues.norm()));
}

TEST_CASE("modes: a massless retained coordinate is a UserError", "[linear]") {
  Model model = make_model(test_models::chain2::desc());
  set_parameter(model, "m2", 0.0);
  Data data(model);
  LinearSystem lin(model, {});
  linearize(model, data, lin, Eigen::VectorXd::Zero(2), Eigen::VectorXd(0));
  Modes modes(lin);
  CHECK_THROWS_AS(compute_modes(lin, modes), UserError);
}

TEST_CASE("modes: shipped pendulum model, small-oscillation frequency", "[linear][shipped]") {
  // models/pendulum.toml: point mass on a rod L = 1 m, g = 9.81 m/s²: f = √(g/L)/(2π).
  Model model = load_model("pendulum");
  Data data(model);
  LinearSystem lin(model, {});
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq), u = Eigen::VectorXd::Zero(model.nu);
  linearize(model, data, lin, q, u);
  Modes modes(lin);
  compute_modes(lin, modes);
  const double L = model.parameter_values[model.parameter_index("L")];
  const double g = model.parameter_values[model.parameter_index("g")];
  CHECK(L == 1.0);
  CHECK(g == 9.81);
  CHECK(modes.frequencies_hz(0) == Approx(std::sqrt(g / L) / (2 * M_PI)).epsilon(1e-12));
}

TEST_CASE("modes: shipped double pendulum, small oscillations", "[linear][shipped]") {
  // Two point masses on rods L1, L2 hanging at rest (Goldstein, Classical Mechanics, §6.4 form):
  // with absolute angles, M = [(m1+m2) L1², m2 L1 L2; m2 L1 L2, m2 L2²], K = g diag((m1+m2) L1, m2 L2),
  // so ω⁴ − ω² (m1+m2) g (L1+L2)/(m1 L1 L2) + (m1+m2) g²/(m1 L1 L2) = 0. The frequencies do not
  // depend on the coordinates (the model uses relative angles, whose M depends on q).
  Model model = load_model("double_pendulum");
  Data data(model);
  LinearSystem lin(model, {});
  linearize(model, data, lin, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(model.nu));
  Modes modes(lin);
  compute_modes(lin, modes);
  auto p = [&](const char* n) { return model.parameter_values[model.parameter_index(n)]; };
  const double m1 = p("m1"), m2 = p("m2"), L1 = p("L1"), L2 = p("L2"), g = p("g");
  const double b = (m1 + m2) * g * (L1 + L2) / (m1 * L1 * L2), c = (m1 + m2) * g * g / (m1 * L1 * L2);
  const double w2[2] = {(b - std::sqrt(b * b - 4 * c)) / 2, (b + std::sqrt(b * b - 4 * c)) / 2};
  for (int r = 0; r < 2; ++r)
    CHECK(modes.frequencies_hz(r) == Approx(std::sqrt(w2[r]) / (2 * M_PI)).epsilon(1e-12));
  CHECK(modes.warnings.empty());
}

TEST_CASE("modes: free-free chain has a rigid-body mode", "[linear]") {
  // k1 = 0: the two masses float; ω = 0 (rigid translation, equal displacements) and
  // ω² = k2 (m1 + m2)/(m1 m2) (masses in opposition; Rao, Mechanical Vibrations, §5.7).
  Model model = make_model(test_models::chain2::desc());
  set_parameter(model, "k1", 0.0);
  Data data(model);
  LinearSystem lin(model, {});
  linearize(model, data, lin, Eigen::VectorXd::Zero(2), Eigen::VectorXd(0));
  Modes modes(lin);
  compute_modes(lin, modes);
  const double m1 = 2, m2 = 1, k2 = 1000;
  CHECK(modes.frequencies_hz(0) == 0.0);
  CHECK(modes.shapes(0, 0) == Approx(modes.shapes(1, 0)).epsilon(1e-12));
  CHECK(modes.frequencies_hz(1) ==
        Approx(std::sqrt(k2 * (m1 + m2) / (m1 * m2)) / (2 * M_PI)).epsilon(1e-12));
  CHECK(modes.warnings.size() == 1);
}

TEST_CASE("modes: one beam element clamped through the model interface", "[linear][beam]") {
  // The cantilever of Appendix A link 1 as a 12-coordinate model with node 1 clamped by name:
  // bending ω̄ = √(612 ∓ 96√39) = 3.53273, 34.8069 (field notes; derivation in
  // tests/generator/beam_element_test.cpp), axial √3 √(E/ρ)/L, torsion √3 √(G J/(ρ Ip))/L.
  Model model = make_model(test_models::beam12::desc());
  Data data(model);
  LinearSystem lin(model, test_models::beam12::node1);
  REQUIRE(lin.size() == 6);
  linearize(model, data, lin, Eigen::VectorXd::Zero(12), Eigen::VectorXd(0));
  Modes modes(lin);
  compute_modes(lin, modes);
  CHECK(modes.warnings.empty());
  const double E = 2.1e11, G = E / 2.6, rho = 7800, A = 0.015, L = 1, I = 2.8125e-5;
  const double J = A * A * (1.0 / 3.0 - 0.21 * 11.0 / 12.0);
  const double to_hz = 1 / (2 * M_PI), s = std::sqrt(E * I / (rho * A)) / (L * L);
  const double b1 = std::sqrt(612.0 - 96.0 * std::sqrt(39.0)) * s,
               b2 = std::sqrt(612.0 + 96.0 * std::sqrt(39.0)) * s;
  const double expected[6] = {b1, b1, std::sqrt(3 * G * J / (rho * 2 * I)) / L, b2, b2,
                              std::sqrt(3 * E / rho) / L};
  for (int k = 0; k < 6; ++k)
    CHECK(modes.frequencies_hz(k) == Approx(expected[k] * to_hz).epsilon(1e-9));
  const Eigen::MatrixXd PtMP = modes.shapes.transpose() * lin.M * modes.shapes;
  CHECK((PtMP - Eigen::MatrixXd::Identity(6, 6)).norm() == Approx(0).margin(1e-10));
}
