// What SDM and FDM share (runtime/milling/lobes_delay_map.cpp): the eigenvalues of the Arnoldi
// Hessenberg matrix, against matrices with known eigenvalues and Eigen's dense eigensolver.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <random>

#include "milling/lobes.hpp"

using namespace robomill::milling;

namespace {
// A matrix similar to a block-diagonal one of known eigenvalues (1 x 1 real blocks and 2 x 2
// blocks [[re, im], [-im, re]]), by a random orthogonal change of basis, brought back to upper
// Hessenberg form by Eigen's Householder reduction.
Eigen::MatrixXd hessenberg_with(const std::vector<std::complex<double>>& eigenvalues, std::mt19937& rng) {
  const int n = int(eigenvalues.size());
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(n, n);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < n; ++i) {
    const auto l = eigenvalues[i];
    if (l.imag() != 0) {
      T(i, i) = T(i + 1, i + 1) = l.real();
      T(i, i + 1) = l.imag(), T(i + 1, i) = -l.imag();
      ++i;  // the next entry is the conjugate
    } else {
      T(i, i) = l.real();
    }
  }
  for (int c = 0; c < n; ++c)  // non-normal, as an Arnoldi matrix is, outside the 2 x 2 blocks
    for (int r = 0; r < c; ++r)
      if (!(r + 1 == c && T(c, r) != 0)) T(r, c) += 0.3 * u(rng);
  Eigen::MatrixXd R(n, n);
  for (int i = 0; i < R.size(); ++i) R(i) = u(rng);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(R).householderQ();
  Eigen::MatrixXd H = Eigen::HessenbergDecomposition<Eigen::MatrixXd>(Q * T * Q.transpose()).matrixH();
  return H;
}

// The largest distance from a value of one set to the nearest of the other, both ways, for the
// values of modulus above `floor`.
double spectral_distance(const std::vector<std::complex<double>>& a, const std::vector<std::complex<double>>& b,
                         double floor = 0) {
  double worst = 0;
  for (int pass = 0; pass < 2; ++pass)
    for (const auto& x : pass ? a : b) {
      if (std::abs(x) <= floor) continue;
      double nearest = 1e300;
      for (const auto& y : pass ? b : a) nearest = std::min(nearest, std::abs(x - y));
      worst = std::max(worst, nearest);
    }
  return worst;
}
}  // namespace

TEST_CASE("Hessenberg QR eigenvalues equal the known spectrum of a similar block-diagonal matrix", "[milling][fdm][sdm]") {
  // Reference: the eigenvalues put into the matrix (a similarity keeps them), with the cluster
  // near zero and the complex pairs on and off the unit circle that a milling monodromy has.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 24;
    std::vector<std::complex<double>> eig;
    while (int(eig.size()) < n) {
      const double kind = u(rng);
      if (kind > 0.2 && int(eig.size()) + 2 <= n) {  // a complex pair, modulus up to 1.5
        const std::complex<double> l = std::polar(0.75 * (1 + u(rng)), M_PI * u(rng));
        if (std::abs(l.imag()) < 1e-3) continue;
        eig.push_back(std::complex<double>(l.real(), std::abs(l.imag())));
        eig.push_back(std::complex<double>(l.real(), -std::abs(l.imag())));
      } else if (kind < -0.5) {
        eig.push_back(1e-6 * u(rng));  // the cluster at zero
      } else {
        eig.push_back(1.2 * u(rng));
      }
    }
    Eigen::MatrixXd H = hessenberg_with(eig, rng);
    const double norm = H.cwiseAbs().sum();
    std::vector<std::complex<double>> got(n);
    REQUIRE(hessenberg_eigenvalues(H.data(), int(H.rows()), n, got.data()));
    double largest = 0, largest_got = 0;
    for (int i = 0; i < n; ++i) largest = std::max(largest, std::abs(eig[i])), largest_got = std::max(largest_got, std::abs(got[i]));
    INFO("trial " << trial << ", n = " << n);
    CHECK(std::abs(largest_got - largest) < 1e-11 * std::max(largest, norm));  // a matrix of the cluster only: absolute
    // The others within round-off of ||H||, apart from the cluster at zero: a cluster of a
    // non-normal matrix moves by a root of the round-off (about 1e-4 here), in any method.
    CHECK(spectral_distance(got, eig, 0.05) < 1e-9 * norm);
  }
}

TEST_CASE("Hessenberg QR eigenvalues equal Eigen's dense eigensolver on random Hessenberg matrices", "[milling][fdm][sdm]") {
  // Reference: Eigen's EigenSolver (its own Hessenberg reduction and real Schur form).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int n : {1, 2, 3, 4, 5, 8, 12, 20, 33, 64}) {
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n + 1, n);  // leading dimension n + 1, as in Arnoldi
    for (int c = 0; c < n; ++c)
      for (int r = 0; r <= std::min(c + 1, n - 1); ++r) H(r, c) = u(rng) * std::pow(0.7, c);
    const Eigen::MatrixXd square = H.topRows(n);
    Eigen::EigenSolver<Eigen::MatrixXd> es(square, false);
    std::vector<std::complex<double>> ref(n), got(n);
    for (int i = 0; i < n; ++i) ref[i] = es.eigenvalues()[i];
    REQUIRE(hessenberg_eigenvalues(H.data(), n + 1, n, got.data()));
    const double norm = square.cwiseAbs().sum();
    double largest = 0, largest_ref = 0;
    for (int i = 0; i < n; ++i) largest = std::max(largest, std::abs(got[i])), largest_ref = std::max(largest_ref, std::abs(ref[i]));
    INFO("n = " << n);
    CHECK(spectral_distance(got, ref) < 1e-10 * norm);
    CHECK(largest == Approx(largest_ref).epsilon(1e-12));
  }
}

TEST_CASE("SDM and FDM: modes with 3-D directions along x and y give the x, y lists' multipliers exactly",
          "[milling][fdm][sdm][modes]") {
  // Reference: the x, y lists: state_space of e_x, e_y directions is the same A, B, C, and a mode
  // along z alone does not enter the cutting plane's dynamics.
  StabilityProblem lists;
  lists.teeth = 2, lists.Kt = 6e8, lists.Kn = 2e8;
  immersion_angles(0.005, 0.01, true, lists.phi_start, lists.phi_exit);
  lists.modes.x = {mode_from_mass(922, 0.011, 0.03993)};
  lists.modes.y = {mode_from_modal(1100, 0.02, 3e7), mode_from_modal(2600, 0.03, 9e7)};
  StabilityProblem directed = lists;
  directed.modes.x.clear(), directed.modes.y.clear();
  directed.modes.directed = {{lists.modes.x[0], Eigen::Vector3d::UnitX()},
                             {lists.modes.y[0], Eigen::Vector3d::UnitY()},
                             {lists.modes.y[1], Eigen::Vector3d::UnitY()},
                             {mode_from_modal(500, 0.02, 1e7), Eigen::Vector3d::UnitZ()}};
  const LinearCuttingSystem a = state_space(lists.modes), b = state_space(directed.modes);
  CHECK(a.A == b.A);
  CHECK(a.B == b.B);
  CHECK(a.C == b.C);
  SdmWorkspace sa(lists, {}), sb(directed, {});
  FdmWorkspace fa(lists, {}), fb(directed, {});
  for (double rpm : {6000.0, 9000.0, 14000.0}) {
    const double s = rpm * 2 * M_PI / 60;
    sa.set_speed(s), sb.set_speed(s), fa.set_speed(s), fb.set_speed(s);
    CHECK(sa.dominant_multiplier(1e-3) == sb.dominant_multiplier(1e-3));
    CHECK(fa.dominant_multiplier(1e-3) == fb.dominant_multiplier(1e-3));
  }
}

TEST_CASE("a mode along a 3-D direction enters the cutting plane with its in-plane components", "[milling][sdm][modes]") {
  // Reference: the receptance C (sI - A)^-1 B of the state space equals d_xy d_xy^T h(s).
  ModalDynamics md;
  md.directed = {{mode_from_modal(900, 0.02, 2e7), Eigen::Vector3d(0.6, 0.0, 0.8)},
                 {mode_from_modal(1300, 0.03, 5e7), Eigen::Vector3d(0.48, 0.6, 0.64)}};
  const LinearCuttingSystem s = state_space(md);
  REQUIRE(s.directions == std::vector<int>{0, 1});
  for (double f : {700.0, 950.0, 1500.0}) {
    const std::complex<double> iw(0, 2 * M_PI * f);
    const Eigen::MatrixXcd G =
        s.C.cast<std::complex<double>>() *
        (iw * Eigen::MatrixXcd::Identity(s.states(), s.states()) - s.A.cast<std::complex<double>>())
            .partialPivLu()
            .solve(s.B.cast<std::complex<double>>());
    const Eigen::Matrix2cd expected = md.receptance(2 * M_PI * f).topLeftCorner<2, 2>();
    CHECK((G - expected).norm() < 1e-12 * expected.norm());
  }
}
