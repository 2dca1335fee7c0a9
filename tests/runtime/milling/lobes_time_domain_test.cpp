#include "milling/lobes_time_domain.hpp"

#include <catch2/catch.hpp>
#include <cmath>

using namespace robomill::milling;

namespace {
StraightCut benchmark_cut(double immersion) {
  StraightCut cut;
  cut.modes.x.push_back(mode_from_mass(922, 0.011, 0.03993));
  cut.tool.diameter = 0.01, cut.tool.teeth = 2;
  cut.law.Ktc = 6e8, cut.law.Krc = 2e8;
  cut.radial_depth = immersion * 0.01;
  cut.up_milling = false;
  cut.feed_per_tooth = 1e-4;
  return cut;
}
StabilityProblem benchmark_problem(double immersion) {
  StabilityProblem p;
  p.teeth = 2, p.Kt = 6e8, p.Kn = 2e8;
  p.modes.x.push_back(mode_from_mass(922, 0.011, 0.03993));
  immersion_angles(immersion * 0.01, 0.01, false, p.phi_start, p.phi_exit);
  return p;
}
}  // namespace

TEST_CASE("time-domain lobes agree with SDM near the lobe bottoms of the slot benchmark",
          "[milling][time-domain]") {
  // Reference: a second method, our SDM (m = 40, itself checked against the published lobes).
  // Short runs (80 tooth periods, 32 steps per mode period) to keep the test fast. At these five
  // speeds the two agree within 5 %; on the steep lobe flanks and at 15900 rpm they do not yet
  // (up to 14 %, see docs/milling.md), so those speeds are not claimed here.
  const std::vector<double> rpm = {5900, 7500, 10000, 10100, 15700};
  std::vector<double> speeds;
  for (double r : rpm) speeds.push_back(r * 2 * M_PI / 60);
  TimeDomainSettings s;
  auto td = time_domain_lobes(benchmark_cut(1.0), speeds, 2e-3, s);
  SdmWorkspace ws(benchmark_problem(1.0), {});
  for (size_t i = 0; i < speeds.size(); ++i) {
    ws.set_speed(speeds[i]);
    double sdm = sdm_critical_depth(ws, 2e-3, 1e-7);
    INFO(rpm[i] << " rpm: time domain " << td[i] << " m, SDM " << sdm << " m");
    CHECK(td[i] == Approx(sdm).epsilon(0.05));
  }
}

TEST_CASE("at a/D = 0.1 the time domain shows the flip lobe SDM predicts", "[milling][time-domain]") {
  // Reference: SDM's multiplier at -1 (period doubling) at 18000 rpm, and Honeycutt & Schmitz's
  // signature of flip chatter: once-per-period samples alternating between two points.
  const double speed = 18000 * 2 * M_PI / 60;
  SdmWorkspace ws(benchmark_problem(0.1), {});
  ws.set_speed(speed);
  bool flip = false;
  const double critical = sdm_critical_depth(ws, 5e-3, 1e-7, &flip);
  REQUIRE(flip);
  TimeDomainSettings s;
  const StraightCut cut = benchmark_cut(0.1);
  auto above = run_milling(straight_cut_scenario(cut, speed, 1.3 * critical, s), false, s.chatter);
  CHECK(above.verdict.chatter);
  CHECK(above.verdict.kind == "flip");
  CHECK(above.verdict.period_two < 0.3);
  auto below = run_milling(straight_cut_scenario(cut, speed, 0.8 * critical, s), false, s.chatter);
  CHECK_FALSE(below.verdict.chatter);
}
