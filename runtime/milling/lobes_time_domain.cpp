#include "milling/lobes_time_domain.hpp"

#include <atomic>
#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

#include "core/error.hpp"

namespace robomill::milling {

MillingScenario straight_cut_scenario(const StraightCut& cut, double speed, double depth,
                                      const TimeDomainSettings& s) {
  MillingScenario sc;
  sc.modes = cut.modes;
  sc.tool = cut.tool;
  sc.tool.rotation = cut.up_milling ? Rotation::counter_clockwise : Rotation::clockwise;
  sc.axial_depth = depth;
  sc.max_disc_thickness = depth;  // a straight tool needs one disc
  if (cut.tool.helix_angle != 0) sc.max_disc_thickness = std::max(depth / 8, 1e-5);
  sc.law = cut.law;
  sc.spindle_speed = speed;
  const double R = 0.5 * cut.tool.diameter, yc = R - cut.radial_depth;
  if (!(cut.radial_depth > 0) || cut.radial_depth > cut.tool.diameter * (1 + 1e-12))
    throw UserError("radial depth must be in (0, diameter]");
  if (!(cut.feed_per_tooth > 0)) throw UserError("feed per tooth must be positive");
  const double tooth_period = 2 * M_PI / (cut.tool.teeth * speed);
  sc.duration = s.tooth_periods * tooth_period;
  const double v = cut.feed_per_tooth / tooth_period;
  const double x0 = 2 * cut.tool.diameter, length = v * sc.duration + cut.tool.diameter;
  sc.path = ToolPath(Eigen::Vector2d(x0, yc), v);
  sc.path.line_to(Eigen::Vector2d(x0 + length, yc));
  sc.workpiece = Surface::rectangle(x0 + length + 2 * cut.tool.diameter, 3 * cut.tool.diameter);
  std::vector<Eigen::Vector2d> pts, hull;
  for (int i = 0; i < 720; ++i) {
    double a = 2 * M_PI * i / 720;
    Eigen::Vector2d r = R * Eigen::Vector2d(std::cos(a), std::sin(a));
    pts.push_back(Eigen::Vector2d(-R, yc) + r);
    pts.push_back(Eigen::Vector2d(x0, yc) + r);
  }
  convex_hull(pts, hull);
  sc.precut.push_back(hull);
  sc.steps_per_tooth_period = steps_per_tooth_period(cut.modes, cut.tool.teeth, speed,
                                                     s.steps_per_revolution,
                                                     s.steps_per_mode_period);
  sc.process = s.process;
  sc.process.surface_angle_step = std::min(sc.process.surface_angle_step, 2 * M_PI);
  return sc;
}

double time_domain_critical_depth(const StraightCut& cut, double speed, double depth_max,
                                  const TimeDomainSettings& s, ChatterVerdict* at_critical,
                                  int* runs) {
  // The search runs on g(a) = ln |mu(a)|, the growth per tooth period of the dominant Floquet
  // multiplier fitted to each run, which is smooth in the depth a near the limit. g(0) is known
  // exactly: without cutting, each mode decays by exp(-zeta w T) per tooth period. Stable and
  // chatter verdicts keep the bracket honest; where a run's g is unusable (saturated chatter,
  // samples on the noise floor) the step is a bisection.
  const double tooth_period = 2 * M_PI / (cut.tool.teeth * speed);
  double g0 = -std::numeric_limits<double>::infinity();
  for (const DirectedMode& m : cut.modes.all()) g0 = std::max(g0, -0.5 * m.mode.damping / m.mode.mass * tooth_period);
  int count = 0;
  struct Point {
    double a, g;  // g NaN: unknown
  };
  auto run = [&](double a, ChatterVerdict& v) {
    ++count;
    v = run_milling(straight_cut_scenario(cut, speed, a, s), false, s.chatter).verdict;
    double g = std::log(v.multiplier);
    if (!std::isfinite(g) || (v.chatter ? g <= 0 : g >= 0)) g = std::nan("");
    return Point{a, g};
  };
  Point lo{0, g0}, lo_prev{0, std::nan("")}, hi{depth_max, std::nan("")};
  ChatterVerdict v, unstable;
  double a = depth_max / 16;
  // Up: the secant through the last two stable runs predicts the root; the next run goes 10 %
  // beyond it to bracket it, within [1.05, 3] times the last stable depth.
  for (;;) {
    Point p = run(a, v);
    if (v.chatter) {
      hi = p, unstable = v;
      break;
    }
    if (a >= depth_max) {
      if (at_critical) *at_critical = v;
      if (runs) *runs = count;
      return depth_max;
    }
    lo_prev = lo, lo = p;
    double next = 3 * a;
    if (!std::isnan(lo.g) && !std::isnan(lo_prev.g) && lo.g > lo_prev.g)
      next = 1.1 * (lo.a - lo.g * (lo.a - lo_prev.a) / (lo.g - lo_prev.g));
    a = std::min(depth_max, std::clamp(next, 1.05 * lo.a, 3 * lo.a));
  }
  // Within the bracket: false position on g (Illinois: a side kept twice has its g halved), each
  // trial pushed at least a third of the tolerance inside, so the bracket closes from both sides.
  int kept_side = 0;
  double g_lo = lo.g, g_hi = hi.g;
  while (hi.a - lo.a > s.relative_tolerance * hi.a) {
    const double width = hi.a - lo.a, margin = std::max(0.34 * s.relative_tolerance * hi.a,
                                                        0.02 * width);
    double next = 0.5 * (lo.a + hi.a);
    if (!std::isnan(g_lo) && !std::isnan(g_hi) && g_hi > g_lo)
      next = lo.a - g_lo * width / (g_hi - g_lo);
    next = std::clamp(next, lo.a + margin, hi.a - margin);
    Point p = run(next, v);
    if (v.chatter) {
      hi = p, g_hi = p.g, unstable = v;
      if (kept_side == -1) g_lo *= 0.5;
      kept_side = -1;
    } else {
      lo = p, g_lo = p.g;
      if (kept_side == 1) g_hi *= 0.5;
      kept_side = 1;
    }
  }
  if (at_critical) *at_critical = unstable;
  if (runs) *runs = count;
  if (!std::isnan(lo.g) && !std::isnan(hi.g) && hi.g > lo.g)
    return lo.a - lo.g * (hi.a - lo.a) / (hi.g - lo.g);
  return 0.5 * (lo.a + hi.a);
}

std::vector<double> time_domain_lobes(const StraightCut& cut, const std::vector<double>& speeds,
                                      double depth_max, const TimeDomainSettings& s,
                                      std::vector<ChatterVerdict>* verdicts,
                                      std::vector<int>* runs) {
  std::vector<double> depth(speeds.size());
  std::vector<ChatterVerdict> v(speeds.size());
  std::vector<int> count(speeds.size(), 0);
  std::atomic<size_t> next{0};
  std::vector<std::string> errors(std::max(1, s.threads));
  auto work = [&](int id) {
    try {
      for (size_t i; (i = next++) < speeds.size();)
        depth[i] = time_domain_critical_depth(cut, speeds[i], depth_max, s, &v[i], &count[i]);
    } catch (const std::exception& e) {
      errors[id] = e.what();
      next = speeds.size();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < s.threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (auto& th : pool) th.join();
  for (const auto& e : errors)
    if (!e.empty()) throw std::runtime_error(e);
  if (verdicts) *verdicts = v;
  if (runs) *runs = count;
  return depth;
}

}  // namespace robomill::milling
