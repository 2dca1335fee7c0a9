#include "milling/lobes_time_domain.hpp"
#include "milling/case_file.hpp"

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
// Time-domain lobes in the small-feed limit (0.01 mm/tooth, 64 steps per mode period) against SDM
// (m = 100) at each speed: depth within 5 %, the same bifurcation.
void check_against_sdm(double immersion, const std::vector<double>& rpm, double depth_max) {
  std::vector<double> speeds;
  for (double r : rpm) speeds.push_back(r * 2 * M_PI / 60);
  StraightCut cut = benchmark_cut(immersion);
  cut.feed_per_tooth = 1e-5;
  TimeDomainSettings s;
  s.steps_per_mode_period = 64;
  std::vector<ChatterVerdict> verdicts;
  auto td = time_domain_lobes(cut, speeds, depth_max, s, &verdicts);
  SdmSettings sdm_settings;
  sdm_settings.intervals = 100;
  SdmWorkspace ws(benchmark_problem(immersion), sdm_settings);
  for (size_t i = 0; i < speeds.size(); ++i) {
    ws.set_speed(speeds[i]);
    bool flip = false;
    double sdm = sdm_critical_depth(ws, depth_max, 1e-7, &flip);
    INFO(rpm[i] << " rpm: time domain " << td[i] << " m (" << verdicts[i].kind << "), SDM " << sdm
                << " m (" << (flip ? "flip" : "hopf") << ")");
    CHECK(td[i] == Approx(sdm).epsilon(0.05));
    CHECK((verdicts[i].kind == "flip") == flip);
  }
}
}  // namespace

TEST_CASE("time-domain lobes agree with SDM at ten speeds of the slot benchmark",
          "[milling][time-domain]") {
  // Reference: a second method, our SDM (m = 100, itself checked against the published lobe
  // bottoms). SDM solves the linearized delay equation, h = (f + x(t) - x(t - tau)) sin(phi), which
  // is the limit of a small feed; the time domain cuts the real trochoidal surface, whose
  // feed-dependent delay moves the lobes by about 1 % of speed per 0.1 mm/tooth here (measured,
  // docs/milling.md). So the comparison runs at 0.01 mm/tooth, with 64 steps per mode period to
  // keep the trapezoidal period error (0.08 %) out of it. The speeds span bottoms, both flanks and
  // the flip lobe at 20000 rpm; where a lobe flank is so steep that 0.2 % of speed changes the
  // depth by 10 % (6500-7100 rpm, 14000 rpm) no two methods can agree to 5 %, so none is chosen.
  check_against_sdm(1.0, {5000, 6000, 7500, 10000, 11000, 15000, 16000, 17500, 18000, 20000}, 2e-3);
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

TEST_CASE("at a/D = 0.1 the time-domain flip and Hopf lobes agree with SDM", "[milling][time-domain]") {
  // Reference: a second method, our SDM (m = 100). Small feed and 64 steps per mode period, as
  // for the slot benchmark: the linear limit SDM solves.
  check_against_sdm(0.1, {16000, 18000, 20000}, 5e-3);
}

TEST_CASE("a stable cut's force repeats each tooth period; chatter puts it off the harmonics",
          "[milling][time-domain]") {
  // Reference: Fourier series. A stable cut is periodic with the tooth period, so the cutting
  // force's spectrum sits on multiples of the tooth-passing frequency; chatter adds the chatter
  // frequency between them. Slot benchmark at 17000 rpm, SDM limit 0.40 mm: 0.2 and 0.6 mm.
  const double speed = 17000 * 2 * M_PI / 60;
  TimeDomainSettings s;
  const StraightCut cut = benchmark_cut(1.0);
  auto stable = run_milling(straight_cut_scenario(cut, speed, 2e-4, s), false, s.chatter);
  auto chatter = run_milling(straight_cut_scenario(cut, speed, 6e-4, s), false, s.chatter);
  REQUIRE_FALSE(stable.verdict.chatter);
  REQUIRE(chatter.verdict.chatter);
  CHECK(stable.verdict.nonharmonic < 0.01);
  CHECK(chatter.verdict.nonharmonic > 0.2);
}

TEST_CASE("the shipped 1-DOF, 2-DOF and 3-D multi-mode benchmarks: the verdict agrees with SDM at 0.5 and 1.5 x its limit",
          "[milling][time-domain][chatter]") {
  // Reference: a second method, SDM (the case's [sdm] intervals) on the same case file. What
  // `robomill mill` runs: the case's straight cut and time-domain settings, at three speeds (the
  // case's, and 0.8 and 1.25 x it), at half and one and a half times SDM's critical depth.
  for (const char* name : {"sdm_1dof_slot", "sdm_1dof_aD01", "sdm_2dof_aD005_up", "sdm_3d_multimode"}) {
    const MillingCase c = read_milling_case(std::string(ROBOMILL_SOURCE_DIR) + "/cases/benchmark/" + name + ".toml");
    const StraightCut cut = straight_cut(c);
    const TimeDomainSettings s = time_domain_settings(c);
    SdmSettings sdm;
    sdm.intervals = c.sdm_intervals;
    SdmWorkspace ws(stability_problem(c), sdm);
    for (double f_speed : {0.8, 1.0, 1.25}) {
      const double speed = f_speed * c.spindle_speed;
      ws.set_speed(speed);
      const double critical = sdm_critical_depth(ws, 2e-2, 1e-7);
      REQUIRE(critical < 2e-2);
      for (double factor : {0.5, 1.5}) {
        const auto v = run_milling(straight_cut_scenario(cut, speed, factor * critical, s), false, s.chatter).verdict;
        INFO(name << " at " << speed * 30 / M_PI << " rpm, " << factor << " x SDM's " << critical << " m: metric "
                  << v.metric << ", multiplier " << v.multiplier << ", confidence " << v.confidence);
        CHECK(v.chatter == (factor > 1));
        CHECK(v.confidence > 0.9);
      }
    }
  }
}
