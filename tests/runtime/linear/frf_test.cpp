// Receptances against closed forms (Ewins, Modal Testing: Theory, Practice and Application, 2nd
// ed., §2.2–2.3): the single-DOF α = 1/(k − ω²m + iωc) projected on the slider's direction, the
// 2-DOF chain's α11 = D22/Δ and α22 = D11/Δ (Cramer's rule on the 2x2 dynamic stiffness), the
// undamped modal sum α_jj = Σ_r φ_jr²/(ω_r² − ω²), and the pendulum's L²/(m g L − ω² m L²).
#include "linear/frf.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <complex>

#include "linear/modes.hpp"
#include "test_models.hpp"

using namespace robomill;
using cd = std::complex<double>;

namespace {
bool close(cd a, cd b, double rel) { return std::abs(a - b) <= rel * std::abs(b); }
}  // namespace

TEST_CASE("frf: inclined single-DOF slider, direct and cross terms", "[linear]") {
  // A force F at the tip does work (cos a, sin a)·F on s, and the tip moves s (cos a, sin a):
  // H = [c², cs; cs, s²] α(ω), α = 1/(k − ω²m + iωc).
  Model model = make_model(test_models::slider::desc());
  Data data(model);
  LinearSystem lin(model, {});
  linearize(model, data, lin, Eigen::VectorXd::Zero(1), Eigen::VectorXd(0));
  Eigen::MatrixXd jxy(2, 1);
  frame_jacobian_xy(model, data, lin, model.output_index("tip"), jxy);
  FrfWorkspace ws(lin);
  const double m = 0.5, k = 2.0e5, c = 20.0, a = 0.6, ca = std::cos(a), sa = std::sin(a);
  const double wn = std::sqrt(k / m);
  for (double w : {0.0, 0.3 * wn, wn, 1.7 * wn, 10 * wn}) {
    const cd alpha = 1.0 / cd(k - w * w * m, w * c);
    const Eigen::Matrix2cd H = receptance(lin, jxy, w, ws);
    INFO("omega = " << w);
    CHECK(close(H(0, 0), ca * ca * alpha, 1e-12));
    CHECK(close(H(0, 1), ca * sa * alpha, 1e-12));
    CHECK(close(H(1, 0), ca * sa * alpha, 1e-12));
    CHECK(close(H(1, 1), sa * sa * alpha, 1e-12));
  }
  // At resonance the receptance is −i/(ω_n c) (quadrature, Ewins §2.2).
  const Eigen::Matrix2cd H = receptance(lin, jxy, wn, ws);
  CHECK(close(H(0, 0) / (ca * ca), cd(0, -1 / (wn * c)), 1e-12));
}

TEST_CASE("frf: damped 2-DOF chain against Cramer's rule", "[linear]") {
  Model model = make_model(test_models::chain2::desc());
  Data data(model);
  LinearSystem lin(model, {});
  linearize(model, data, lin, Eigen::VectorXd::Zero(2), Eigen::VectorXd(0));
  Eigen::MatrixXd j1(2, 2), j2(2, 2);
  frame_jacobian_xy(model, data, lin, model.output_index("mass1"), j1);
  frame_jacobian_xy(model, data, lin, model.output_index("mass2"), j2);
  FrfWorkspace ws(lin);
  const double m1 = 2, m2 = 1, k1 = 3000, k2 = 1000, c1 = 4, c2 = 1.5;
  Eigen::VectorXd f_hz = Eigen::VectorXd::LinSpaced(200, 0.0, 12.0);
  std::vector<Eigen::Matrix2cd> H1, H2;
  frf(lin, j1, f_hz, H1, ws);
  frf(lin, j2, f_hz, H2, ws);
  REQUIRE(H1.size() == 200);
  for (int i = 0; i < f_hz.size(); ++i) {
    const double w = 2 * M_PI * f_hz(i);
    const cd D11(k1 + k2 - w * w * m1, w * (c1 + c2)), D22(k2 - w * w * m2, w * c2),
        D12(-k2, -w * c2);
    const cd det = D11 * D22 - D12 * D12;
    INFO("f = " << f_hz(i));
    CHECK(close(H1[i](0, 0), D22 / det, 1e-10));
    CHECK(close(H2[i](0, 0), D11 / det, 1e-10));
    // Motion along x only: no y response, no y excitation.
    CHECK(std::abs(H1[i](1, 1)) + std::abs(H1[i](0, 1)) + std::abs(H1[i](1, 0)) == 0.0);
  }
}

TEST_CASE("frf: undamped chain equals its modal sum", "[linear]") {
  Model model = make_model(test_models::chain2::desc());
  set_parameter(model, "c1", 0.0);
  set_parameter(model, "c2", 0.0);
  Data data(model);
  LinearSystem lin(model, {});
  linearize(model, data, lin, Eigen::VectorXd::Zero(2), Eigen::VectorXd(0));
  Modes modes(lin);
  compute_modes(lin, modes);
  Eigen::MatrixXd j2(2, 2);
  frame_jacobian_xy(model, data, lin, 1, j2);
  FrfWorkspace ws(lin);
  for (double w : {1.0, 20.0, 35.0, 60.0, 200.0}) {
    cd sum = 0;
    for (int r = 0; r < 2; ++r)
      sum += modes.shapes(1, r) * modes.shapes(1, r) / (modes.eigenvalues(r) - w * w);
    CHECK(close(receptance(lin, j2, w, ws)(0, 0), sum, 1e-10));
  }
}

TEST_CASE("frf: pendulum about its stable equilibrium", "[linear]") {
  // At θ = 0 the bob moves along x by L δθ; a force Fx gives the torque L Fx:
  // Hxx = L² / (m g L − ω² m L²), and no y response (sin 0 = 0).
  Model model = make_model(test_models::pendulum::desc());
  Data data(model);
  LinearSystem lin(model, {});
  linearize(model, data, lin, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1));
  Eigen::MatrixXd jxy(2, 1);
  frame_jacobian_xy(model, data, lin, 0, jxy);
  FrfWorkspace ws(lin);
  const double m = 1.5, L = 0.8, g = 9.81;
  for (double w : {0.0, 1.0, 5.0, 40.0}) {
    const Eigen::Matrix2cd H = receptance(lin, jxy, w, ws);
    CHECK(close(H(0, 0), cd(L * L / (m * g * L - w * w * m * L * L), 0), 1e-12));
    CHECK(std::abs(H(1, 1)) == 0.0);
  }
}

TEST_CASE("frf: cantilever beam tip, static compliance and first resonance", "[linear][beam]") {
  // At ω = 0 the receptance is the static compliance, exact for this element (Timoshenko &
  // Gere): axial L/(EA), transverse L³/(3 E Izz); x and y are uncoupled. Near the first bending
  // frequency the undamped yy receptance grows without bound while xx stays static-like.
  Model model = make_model(test_models::beam12::desc());
  Data data(model);
  LinearSystem lin(model, test_models::beam12::node1);
  linearize(model, data, lin, Eigen::VectorXd::Zero(12), Eigen::VectorXd(0));
  Eigen::MatrixXd jxy(2, 6);
  frame_jacobian_xy(model, data, lin, 0, jxy);
  FrfWorkspace ws(lin);
  const double E = 2.1e11, A = 0.015, L = 1, I = 2.8125e-5, rho = 7800;
  const Eigen::Matrix2cd H0 = receptance(lin, jxy, 0.0, ws);
  CHECK(close(H0(0, 0), cd(L / (E * A), 0), 1e-10));
  CHECK(close(H0(1, 1), cd(L * L * L / (3 * E * I), 0), 1e-10));
  CHECK(std::abs(H0(0, 1)) == 0.0);
  CHECK(std::abs(H0(1, 0)) == 0.0);
  const double w1 = std::sqrt(612.0 - 96.0 * std::sqrt(39.0)) * std::sqrt(E * I / (rho * A)) / (L * L);
  const Eigen::Matrix2cd H1 = receptance(lin, jxy, w1 * (1 - 1e-6), ws);
  CHECK(std::abs(H1(1, 1)) > 1e4 * std::abs(H0(1, 1)));
  CHECK(std::abs(H1(0, 0)) == Approx(std::abs(H0(0, 0))).epsilon(0.01));
}
