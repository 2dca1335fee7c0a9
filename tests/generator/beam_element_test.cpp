// The beam element against closed forms. Data: seed Appendix A, link 1 (L = 1 m, m = 117 kg,
// Iyy = Izz = 2.8125e-5 m^4, steel ρ = 7800 kg/m^3, E = 2.1e11 Pa, ν = 0.3), A = m/(ρL) = 0.015 m².
// The section is not a square with these Iyy, Izz (field notes), so J is an independent input; we
// take J of the square with the same area, J = a⁴ (1/3 − 0.21 (1 − 1/12)) (Roark's rectangle formula).
#include "beam_element.hpp"

#include <catch2/catch.hpp>
#include <ginac/ginac.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.hpp"

using robomill::gen::BeamSection;
using robomill::gen::BendingRotaryInertia;
using robomill::gen::Matrix12d;

namespace {
BeamSection<double> link1() {
  BeamSection<double> s;
  s.E = 2.1e11;
  s.G = robomill::gen::shear_modulus(2.1e11, 0.3);
  s.rho = 7800;
  s.L = 1.0;
  s.A = 117.0 / (s.rho * s.L);
  s.Iyy = 2.8125e-5;
  s.Izz = 2.8125e-5;
  s.J = s.A * s.A * (1.0 / 3.0 - 0.21 * (1.0 - 1.0 / 12.0));
  return s;
}

// Assembles n equal elements along x, clamps node 0; returns (K, M) of the free dofs.
std::pair<Eigen::MatrixXd, Eigen::MatrixXd> cantilever(BeamSection<double> s, int n,
                                                       BendingRotaryInertia r =
                                                           BendingRotaryInertia::exclude) {
  s.L /= n;
  const Matrix12d ke = robomill::gen::beam_stiffness_matrix(s);
  const Matrix12d me = robomill::gen::beam_mass_matrix(s, r);
  const int N = 6 * (n + 1);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(N, N), M = Eigen::MatrixXd::Zero(N, N);
  for (int e = 0; e < n; ++e) {
    K.block<12, 12>(6 * e, 6 * e) += ke;
    M.block<12, 12>(6 * e, 6 * e) += me;
  }
  return {K.bottomRightCorner(N - 6, N - 6), M.bottomRightCorner(N - 6, N - 6)};
}

std::vector<double> omegas(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M) {
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, M);
  REQUIRE(es.info() == Eigen::Success);
  std::vector<double> w;
  for (int i = 0; i < es.eigenvalues().size(); ++i) w.push_back(std::sqrt(es.eigenvalues()(i)));
  std::sort(w.begin(), w.end());
  return w;
}
}  // namespace

TEST_CASE("one clamped beam element: bending, axial and torsional frequencies", "[beam]") {
  const auto s = link1();
  auto [K, M] = cantilever(s, 1);
  REQUIRE(K.rows() == 6);
  const auto w = omegas(K, M);

  // One-element clamped–free bending: det(K − ω²M) = 0 on (w2, θ2) gives, with
  // μ = ω² ρA L⁴ / (420 EI), 35 μ² − 102 μ + 3 = 0, i.e. ω̄² = 612 ∓ 96 √39
  // (ω̄ = ω L² √(ρA/EI)): 3.53273 and 34.8069 (field notes; Petyt, Introduction to Finite
  // Element Vibration Analysis, §3.3).
  const double scale = s.L * s.L * std::sqrt(s.rho * s.A / (s.E * s.Izz));
  const double b1 = std::sqrt(612.0 - 96.0 * std::sqrt(39.0));
  const double b2 = std::sqrt(612.0 + 96.0 * std::sqrt(39.0));
  CHECK(b1 == Approx(3.53273).epsilon(1e-5));
  CHECK(b2 == Approx(34.8069).epsilon(1e-5));

  // Axial: K = EA/L, M = ρAL/3 on u2 ⇒ ω = √3 √(E/ρ) / L.
  // Torsion: K = GJ/L, M = ρ Ip L/3 on θx2 ⇒ ω = √3 √(G/ρ) / L · √(J/Ip), Ip = Iyy + Izz.
  const double axial = std::sqrt(3.0) * std::sqrt(s.E / s.rho) / s.L;
  const double torsion =
      std::sqrt(3.0) * std::sqrt(s.G / s.rho) / s.L * std::sqrt(s.J / (s.Iyy + s.Izz));
  // Iyy = Izz: each bending frequency appears twice (x-y and x-z planes).
  std::vector<double> expected{b1 / scale, b1 / scale, b2 / scale, b2 / scale, axial, torsion};
  std::sort(expected.begin(), expected.end());
  for (int i = 0; i < 6; ++i) CHECK(w[i] == Approx(expected[i]).epsilon(1e-9));

  // Dimensionless, against the published values to 1e-5. Order for link 1: bending 1 (794 rad/s,
  // twice), torsion (4184), bending 2 (7821, twice), axial (8987).
  CHECK(w[2] == Approx(torsion).epsilon(1e-9));
  CHECK(w[5] == Approx(axial).epsilon(1e-9));
  CHECK(w[0] * scale == Approx(3.53273).epsilon(1e-5));
  CHECK(w[1] * scale == Approx(3.53273).epsilon(1e-5));
  CHECK(w[3] * scale == Approx(34.8069).epsilon(1e-5));
  CHECK(w[4] * scale == Approx(34.8069).epsilon(1e-5));

  // 0.48 % above the continuum 1.87510² = 3.51602 (Euler–Bernoulli clamped–free, Blevins,
  // Formulas for Natural Frequency and Mode Shape, table 8-1).
  const double excess = 100.0 * (w[0] * scale / 3.51602 - 1.0);
  CHECK(excess == Approx(0.48).margin(0.005));
}

TEST_CASE("one clamped beam element: static tip load is exact", "[beam]") {
  // Cubic Hermite shape functions contain the exact cantilever solution under a tip load:
  // deflection P L³/(3EI), rotation P L²/(2EI) (Timoshenko & Gere, Mechanics of Materials).
  // A hypothetical Iyy = 2 Izz checks that each plane takes its own second moment and sign:
  // θz = +duy/dx, θy = −duz/dx.
  auto s = link1();
  s.Iyy = 2.0 * s.Izz;
  auto [K, M] = cantilever(s, 1);
  const double P = 1000.0;
  Eigen::VectorXd F = Eigen::VectorXd::Zero(6);
  F(1) = P;  // Fy at node 2
  F(2) = P;  // Fz at node 2
  const Eigen::VectorXd u = K.ldlt().solve(F);
  const double L = s.L;
  CHECK(u(1) == Approx(P * L * L * L / (3 * s.E * s.Izz)).epsilon(1e-12));
  CHECK(u(5) == Approx(P * L * L / (2 * s.E * s.Izz)).epsilon(1e-12));
  CHECK(u(2) == Approx(P * L * L * L / (3 * s.E * s.Iyy)).epsilon(1e-12));
  CHECK(u(4) == Approx(-P * L * L / (2 * s.E * s.Iyy)).epsilon(1e-12));
  CHECK(u(0) == Approx(0).margin(1e-20));
  CHECK(u(3) == Approx(0).margin(1e-20));

  // The same holds for a mesh (nodal values of the exact solution are reproduced).
  auto [K4, M4] = cantilever(s, 4);
  Eigen::VectorXd F4 = Eigen::VectorXd::Zero(K4.rows());
  F4(K4.rows() - 5) = P;
  const Eigen::VectorXd u4 = K4.ldlt().solve(F4);
  CHECK(u4(K4.rows() - 5) == Approx(P * L * L * L / (3 * s.E * s.Izz)).epsilon(1e-10));
  CHECK(u4(K4.rows() - 1) == Approx(P * L * L / (2 * s.E * s.Izz)).epsilon(1e-10));
}

TEST_CASE("refined cantilever converges monotonically from above to the continuum", "[beam]") {
  // Consistent-mass FEM is a Rayleigh–Ritz method: each refinement (nested spaces) lowers the
  // frequency, never below the continuum 3.51602 (Blevins table 8-1).
  const auto s = link1();
  const double scale = s.L * s.L * std::sqrt(s.rho * s.A / (s.E * s.Izz));
  double previous = 1e300;
  for (int n : {1, 2, 4, 8}) {
    auto [K, M] = cantilever(s, n);
    const double b = omegas(K, M)[0] * scale;
    INFO("n = " << n << ", ω̄1 = " << b);
    CHECK(b < previous);
    CHECK(b > 3.51602 - 1e-5);
    previous = b;
  }
  CHECK(previous == Approx(3.51602).epsilon(1e-5));
}

TEST_CASE("beam element rigid-body motions", "[beam]") {
  // Rigid motions lie in the shape-function space, so the consistent mass gives the rigid
  // inertia exactly (m = ρAL, about node 1: ρAL³/3, plus ρIL with the sections' rotary inertia,
  // plus ρIpL about x) and the stiffness gives no force.
  auto s = link1();
  s.Iyy = 2.0 * s.Izz;
  const double L = s.L, m = s.rho * s.A * s.L;
  const Matrix12d K = robomill::gen::beam_stiffness_matrix(s);
  const Matrix12d M = robomill::gen::beam_mass_matrix(s);
  const Matrix12d Mr = robomill::gen::beam_mass_matrix(s, BendingRotaryInertia::include);
  using V = Eigen::Matrix<double, 12, 1>;
  std::vector<V> rigid(6, V::Zero());
  for (int i = 0; i < 3; ++i) rigid[i](i) = rigid[i](6 + i) = 1;  // translations
  rigid[3](3) = rigid[3](9) = 1;                                   // about x
  rigid[4](4) = rigid[4](10) = 1, rigid[4](8) = -L;                // about y: uz = −x θ
  rigid[5](5) = rigid[5](11) = 1, rigid[5](7) = L;                 // about z: uy = +x θ
  for (const auto& v : rigid) CHECK((K * v).norm() <= 1e-6 * K.norm() * v.norm());
  for (int i = 0; i < 3; ++i) CHECK(rigid[i].dot(M * rigid[i]) == Approx(m).epsilon(1e-12));
  const double Ip = s.Iyy + s.Izz;
  CHECK(rigid[3].dot(M * rigid[3]) == Approx(s.rho * Ip * L).epsilon(1e-12));
  CHECK(rigid[4].dot(M * rigid[4]) == Approx(m * L * L / 3).epsilon(1e-12));
  CHECK(rigid[5].dot(M * rigid[5]) == Approx(m * L * L / 3).epsilon(1e-12));
  CHECK(rigid[4].dot(Mr * rigid[4]) == Approx(m * L * L / 3 + s.rho * s.Iyy * L).epsilon(1e-12));
  CHECK(rigid[5].dot(Mr * rigid[5]) == Approx(m * L * L / 3 + s.rho * s.Izz * L).epsilon(1e-12));
  CHECK((M - M.transpose()).norm() == 0);
  CHECK((K - K.transpose()).norm() == 0);
}

TEST_CASE("beam element templates give exact rational coefficients with GiNaC", "[beam]") {
  // Textbook entries (Przemieniecki 1968, consistent mass and stiffness of a space frame element).
  using GiNaC::ex;
  GiNaC::symbol E("E"), G("G"), rho("rho"), A("A"), L("L"), Iyy("Iyy"), Izz("Izz"), J("J");
  BeamSection<ex> s{E, G, rho, A, L, Iyy, Izz, J};
  const auto m = robomill::gen::beam_mass(s);
  const auto k = robomill::gen::beam_stiffness(s);
  auto same = [](const ex& a, const ex& b) { return (a - b).normal().is_zero(); };
  CHECK(same(m[1][1], ex(13) / 35 * rho * A * L));
  CHECK(same(m[1][5], ex(11) / 210 * rho * A * L * L));
  CHECK(same(m[2][4], -ex(11) / 210 * rho * A * L * L));
  CHECK(same(m[1][11], -ex(13) / 420 * rho * A * L * L));
  CHECK(same(m[2][10], ex(13) / 420 * rho * A * L * L));
  CHECK(same(m[3][9], rho * (Iyy + Izz) * L / 6));
  CHECK(same(k[1][5], 6 * E * Izz / (L * L)));
  CHECK(same(k[2][4], -6 * E * Iyy / (L * L)));
  CHECK(same(k[3][9], -G * J / L));

  // Substituting the link-1 numbers gives the numerical matrices.
  const auto d = link1();
  GiNaC::lst values{E == d.E, G == d.G, rho == d.rho, A == d.A, L == d.L, Iyy == d.Iyy,
                    Izz == d.Izz, J == d.J};
  const Matrix12d Md = robomill::gen::beam_mass_matrix(d);
  const Matrix12d Kd = robomill::gen::beam_stiffness_matrix(d);
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j) {
      const double mv = GiNaC::ex_to<GiNaC::numeric>(m[i][j].subs(values).evalf()).to_double();
      const double kv = GiNaC::ex_to<GiNaC::numeric>(k[i][j].subs(values).evalf()).to_double();
      CHECK(mv == Approx(Md(i, j)).epsilon(1e-13).margin(1e-300));
      CHECK(kv == Approx(Kd(i, j)).epsilon(1e-13).margin(1e-300));
    }
}

TEST_CASE("beam element rejects bad sections", "[beam]") {
  auto s = link1();
  s.A = -1;
  CHECK_THROWS_AS(robomill::gen::beam_mass_matrix(s), robomill::UserError);
  s = link1();
  s.J = std::nan("");
  CHECK_THROWS_AS(robomill::gen::beam_stiffness_matrix(s), robomill::UserError);
  CHECK_THROWS_AS(robomill::gen::shear_modulus(2.1e11, 0.5), robomill::UserError);
}
