#include "milling/lobes_time_domain.hpp"

#include <atomic>
#include <cmath>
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
                                  const TimeDomainSettings& s, ChatterVerdict* at_critical) {
  auto verdict = [&](double depth) {
    return run_milling(straight_cut_scenario(cut, speed, depth, s), false, s.chatter).verdict;
  };
  // Up from a small depth by factors of 1.6 to the first unstable run, then bisection: far above
  // the boundary the cut is strongly nonlinear (the tool leaves the material) and says little.
  double lo = 0, hi = depth_max / 40;
  ChatterVerdict unstable;
  for (;;) {
    ChatterVerdict v = verdict(hi);
    if (v.chatter) {
      unstable = v;
      break;
    }
    if (hi >= depth_max) {
      if (at_critical) *at_critical = v;
      return depth_max;
    }
    lo = hi;
    hi = std::min(depth_max, 1.6 * hi);
  }
  while (hi - lo > s.relative_tolerance * hi) {
    double mid = 0.5 * (lo + hi);
    ChatterVerdict v = verdict(mid);
    if (v.chatter)
      hi = mid, unstable = v;
    else
      lo = mid;
  }
  if (at_critical) *at_critical = unstable;
  return 0.5 * (lo + hi);
}

std::vector<double> time_domain_lobes(const StraightCut& cut, const std::vector<double>& speeds,
                                      double depth_max, const TimeDomainSettings& s,
                                      std::vector<ChatterVerdict>* verdicts) {
  std::vector<double> depth(speeds.size());
  std::vector<ChatterVerdict> v(speeds.size());
  std::atomic<size_t> next{0};
  std::vector<std::string> errors(std::max(1, s.threads));
  auto work = [&](int id) {
    try {
      for (size_t i; (i = next++) < speeds.size();)
        depth[i] = time_domain_critical_depth(cut, speeds[i], depth_max, s, &v[i]);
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
  return depth;
}

}  // namespace robomill::milling
