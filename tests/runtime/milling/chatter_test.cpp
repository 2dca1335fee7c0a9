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
  auto s = assess_chatter(stable, {}, {}, 0);
  CHECK_FALSE(s.chatter);
  CHECK(s.kind == "stable");
  CHECK(s.growth < 0);
  auto h = assess_chatter(hopf, {}, {}, 0);
  CHECK(h.chatter);
  CHECK(h.kind == "hopf");
  auto f = assess_chatter(flip, {}, {}, 0);
  CHECK(f.chatter);
  CHECK(f.kind == "flip");
  CHECK(f.period_two < 0.1);
}

TEST_CASE("a saturated chatter that no longer grows is still chatter", "[milling][chatter]") {
  // Reference: the tool leaving the cut bounds the amplitude (Tlusty's nonlinearity); the samples
  // keep a spread comparable to the vibration itself.
  std::vector<Vector2d> sat;
  for (int k = 0; k < 100; ++k) sat.push_back(1e-5 * Vector2d(std::cos(2.3 * k), std::sin(2.3 * k)));
  CHECK(assess_chatter(sat, {}, {}, 0).chatter);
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

TEST_CASE("the dominant multiplier is recovered from once-per-period samples", "[milling][chatter]") {
  // Reference: samples built from known multipliers, a fixed point plus a slowly growing complex
  // pair (|mu| = 1.02) and a fast decaying real one (0.4); and a flip pair (mu = -0.97).
  std::vector<Vector2d> hopf, flip;
  const Vector2d rest(3e-6, -2e-6);
  for (int k = 0; k < 80; ++k) {
    const double a = 0.7 * k;
    hopf.push_back(rest + 1e-7 * std::pow(1.02, k) * Vector2d(std::cos(a), 0.3 * std::sin(a + 0.4)) +
                   4e-6 * std::pow(0.4, k) * Vector2d(1, 1));
    flip.push_back(rest + 2e-7 * std::pow(-0.97, k) * Vector2d(1, 0.5));
  }
  CHECK(dominant_multiplier(hopf, 20, 1e-12) == Approx(1.02).epsilon(1e-6));
  CHECK(dominant_multiplier(flip, 20, 1e-12) == Approx(0.97).epsilon(1e-6));
  // on the noise floor there is nothing to fit
  CHECK(std::isnan(dominant_multiplier(flip, 20, 1e-3)));
  // the verdict follows the multiplier, not the trend of a beating transient
  auto v = assess_chatter(hopf, {}, {}, 0);
  CHECK(v.multiplier == Approx(1.02).epsilon(1e-6));
  CHECK(v.chatter);
}

TEST_CASE("a spread of the order of the feed is chatter even when |mu| looks like 1",
          "[milling][chatter]") {
  // Reference: a stable cut repeats itself once per tooth period to far better than the feed; a
  // limit cycle of the tool jumping out of the cut (Tlusty's nonlinearity) has |mu| = 1 exactly.
  std::vector<Vector2d> cycle;
  for (int k = 0; k < 100; ++k) cycle.push_back(5e-5 * Vector2d(std::cos(0.3 * k), 0.2));
  ChatterSettings s;
  s.feed_per_tooth = 1e-5;
  CHECK(assess_chatter(cycle, {}, {}, 0, s).chatter);
  s.feed_per_tooth = 1e-3;  // the same spread is small next to a large feed: the fit decides
  auto v = assess_chatter(cycle, {}, {}, 0, s);
  CHECK(v.multiplier == Approx(1.0).epsilon(1e-7));
  CHECK_FALSE(v.chatter);
}

TEST_CASE("the forced period is the tooth periods that hold a whole number of controller samples",
          "[milling][chatter]") {
  // Reference: arithmetic. One tooth at N rpm against a 100 Hz controller: q tooth periods of
  // 60/N s make a whole number of 10 ms samples for q = N / gcd(N, 6000).
  auto q = [](double rpm) { return forced_period_samples(60 / rpm, 0.01); };
  CHECK(q(6000) == 1);
  CHECK(q(4000) == 2);
  CHECK(q(9000) == 3);
  CHECK(q(7000) == 7);
  CHECK(q(11000) == 11);
  CHECK(q(6000 * M_PI) == 1);  // never commensurate: nothing to remove
  CHECK(forced_period_samples(0.01, 0) == 1);  // no controller
}

TEST_CASE("a motion forced with a period of q samples is not chatter; a free one growing under it is",
          "[milling][chatter]") {
  // Reference: the superposition of a q-periodic forced response (a controller's held voltages
  // beating with the tooth period, seen in the samples at j/q cycles per sample) and a free
  // vibration mu^k. X_k - X_k-q removes the first exactly and keeps mu. Judged on X_k - X_k-1, the
  // beating alone fits |mu| near 1 and looks like growth at its minima (the verdict's old error
  // on the paper robot at 7000 rpm, q = 7).
  const int q = 7;
  std::vector<Vector2d> forced, growing;
  for (int k = 0; k < 400; ++k) {
    Vector2d f(1e-7 * std::cos(2 * M_PI * 2 * k / q) + 6e-8 * std::cos(2 * M_PI * 3 * k / q + 1),
               1e-9 * std::sin(2 * M_PI * k / q));
    const Vector2d free = 1e-7 * std::exp(-0.004 * k) * Vector2d(std::cos(1.1 * k), std::sin(1.1 * k));
    forced.push_back(Vector2d(4e-5, 0) + f + free);
    growing.push_back(Vector2d(4e-5, 0) + f + 1e-8 * std::exp(0.02 * k) * Vector2d(std::cos(1.1 * k), 0.3 * std::sin(1.1 * k)));
  }
  ChatterSettings s;
  s.feed_per_tooth = 4e-5;
  s.saturation_horizon = 1;
  s.forced_period = q;
  const auto v = assess_chatter(forced, {}, {}, 0, s);
  CHECK_FALSE(v.chatter);
  CHECK(v.multiplier == Approx(std::exp(-0.004)).epsilon(0.01));
  CHECK(v.confidence > 0.9);
  const auto g = assess_chatter(growing, {}, {}, 0, s);
  CHECK(g.chatter);
  CHECK(g.multiplier == Approx(std::exp(0.02)).epsilon(0.01));
  CHECK(g.confidence > 0.8);
}

TEST_CASE("with a saturation horizon a jump or a levelling-off is not chatter, steady growth is",
          "[milling][chatter]") {
  // Reference: an unstable linear vibration grows by the same factor every period until the tool
  // leaves the cut; a stable mode kicked once decays after the kick, and one driven towards a
  // bounded level grows ever slower (1 - exp(-t/T)).
  std::vector<Vector2d> kicked, levelling, steady;
  for (int k = 0; k < 500; ++k) {
    const Vector2d c(std::cos(1.3 * k), std::sin(1.3 * k));
    const double kick = k < 420 ? 1e-8 * std::exp(-0.01 * k) : 1e-7 * std::exp(-0.005 * (k - 420));
    kicked.push_back(Vector2d(3e-5, 0) + kick * c);
    levelling.push_back(Vector2d(3e-5, 0) + 2e-6 * (1 - std::exp(-0.01 * k)) * c);
    steady.push_back(Vector2d(3e-5, 0) + 1e-8 * std::exp(0.015 * k) * c);
  }
  ChatterSettings s;
  s.feed_per_tooth = 3e-5;
  s.saturation_horizon = 1;
  CHECK_FALSE(assess_chatter(kicked, {}, {}, 0, s).chatter);
  CHECK_FALSE(assess_chatter(levelling, {}, {}, 0, s).chatter);
  const auto v = assess_chatter(steady, {}, {}, 0, s);
  CHECK(v.chatter);
  CHECK(v.confidence > 0.8);
  // growth too slow to reach the saturation spread within the horizon: stable, the less sure the
  // nearer it comes
  std::vector<Vector2d> slow, less_slow;
  for (int k = 0; k < 500; ++k) {
    const Vector2d c(std::cos(1.3 * k), std::sin(1.3 * k));
    slow.push_back(Vector2d(3e-5, 0) + 1e-8 * std::exp(0.0015 * k) * c);
    less_slow.push_back(Vector2d(3e-5, 0) + 1e-8 * std::exp(0.007 * k) * c);
  }
  const auto w = assess_chatter(slow, {}, {}, 0, s), w2 = assess_chatter(less_slow, {}, {}, 0, s);
  CHECK_FALSE(w.chatter);
  CHECK_FALSE(w2.chatter);
  CHECK(w2.confidence < w.confidence);
  CHECK(w2.confidence < 0.999);
}
