#include "milling/chatter.hpp"

#include <catch2/catch.hpp>
#include <cmath>

using namespace robomill::milling;
using Eigen::Vector2d;

// Reference for the three patterns: Honeycutt & Schmitz 2016 -- once-per-period samples of a
// stable cut converge to a point, secondary Hopf spreads them on an ellipse whose spread grows,
// period doubling alternates between two points.
TEST_CASE("Poincare samples: converging is stable, growing spiral is Hopf, alternating is flip",
          "[milling][chatter]") {
  std::vector<Vector2d> stable, hopf, flip;
  const Vector2d rest(2e-5, -1e-5);
  for (int k = 0; k < 100; ++k) {
    double a = 2.3 * k;  // incommensurate rotation per period
    stable.push_back(rest + 1e-5 * std::exp(-0.05 * k) * Vector2d(std::cos(a), std::sin(a)));
    hopf.push_back(rest + 1e-6 * std::exp(0.03 * k) * Vector2d(std::cos(a), 0.5 * std::sin(a)));
    flip.push_back(rest + 1e-6 * std::exp(0.03 * k) * Vector2d(k % 2 ? 1 : -1, 0.2));
  }
  auto s = assess_chatter(stable, {}, 0);
  CHECK_FALSE(s.chatter);
  CHECK(s.kind == "stable");
  CHECK(s.growth < 0);
  auto h = assess_chatter(hopf, {}, 0);
  CHECK(h.chatter);
  CHECK(h.kind == "hopf");
  auto f = assess_chatter(flip, {}, 0);
  CHECK(f.chatter);
  CHECK(f.kind == "flip");
  CHECK(f.period_two < 0.1);
}

TEST_CASE("a saturated chatter that no longer grows is still chatter", "[milling][chatter]") {
  // Reference: the tool leaving the cut bounds the amplitude (Tlusty's nonlinearity); the samples
  // keep a spread comparable to the vibration itself.
  std::vector<Vector2d> sat;
  for (int k = 0; k < 100; ++k) sat.push_back(1e-5 * Vector2d(std::cos(2.3 * k), std::sin(2.3 * k)));
  CHECK(assess_chatter(sat, {}, 0).chatter);
}

TEST_CASE("non-harmonic share of the spectrum", "[milling][chatter]") {
  // Reference: Parseval; a tooth-passing harmonic and an off-harmonic sine of equal amplitude
  // share the energy half and half (both on exact DFT bins).
  const int m = 50, periods = 40;
  std::vector<double> harmonic, mixed;
  for (int i = 0; i < m * periods; ++i) {
    double t = double(i) / m;  // in tooth periods
    harmonic.push_back(1 + std::cos(2 * M_PI * 2 * t));
    mixed.push_back(std::cos(2 * M_PI * t) + std::sin(2 * M_PI * 1.675 * t));
  }
  CHECK(nonharmonic_fraction(harmonic, m) < 1e-12);
  CHECK(nonharmonic_fraction(mixed, m) == Approx(0.5).epsilon(1e-6));
}
