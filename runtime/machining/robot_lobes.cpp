#include "machining/robot_lobes.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <complex>
#include <ctime>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>

#include "core/error.hpp"
#include "simulate/case_file.hpp"

namespace robomill::machining {

using milling::DelayMapStability;
using milling::StabilityProblem;

LobeBoundary lobe_boundary(DelayMapStability& ws, double depth_max, int steps) {
  LobeBoundary b;
  double stable = 0;
  for (int j = 1; j <= steps; ++j) {
    const double a = depth_max * j / steps;
    const std::complex<double> mu = ws.dominant_multiplier(a);
    if (std::abs(mu) < 1) {
      stable = a;
      continue;
    }
    double lo = stable, hi = a;
    std::complex<double> at_hi = mu;
    while (hi - lo > 1e-4 * depth_max) {
      const double mid = 0.5 * (lo + hi);
      const std::complex<double> m = ws.dominant_multiplier(mid);
      if (std::abs(m) >= 1) hi = mid, at_hi = m;
      else lo = mid;
    }
    b.depth = 0.5 * (lo + hi);
    b.kind = std::abs(at_hi.imag()) < 1e-6 * std::abs(at_hi) && at_hi.real() < 0 ? "flip" : "hopf";
    return b;
  }
  b.depth = depth_max;
  return b;
}

namespace {

// Boundaries at each speed (rad/s), threads over the speeds, one workspace each.
std::vector<LobeBoundary> boundaries(const StabilityProblem& p, bool full, int intervals, const std::vector<double>& speeds,
                                     double depth_max, int steps, int threads) {
  std::vector<LobeBoundary> out(speeds.size());
  auto make = [&]() -> std::unique_ptr<DelayMapStability> {
    if (full) return std::make_unique<milling::FdmWorkspace>(p, milling::FdmSettings{intervals});
    return std::make_unique<milling::SdmWorkspace>(p, milling::SdmSettings{intervals});
  };
  make();  // a bad problem throws here, not in a thread
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto work = [&] {
    try {
      auto ws = make();
      for (size_t i; (i = next++) < speeds.size();) {
        ws->set_speed(speeds[i]);
        out[i] = lobe_boundary(*ws, depth_max, steps);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      failure = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return out;
}

}  // namespace

void check_robot_lobes_settings(const RobotLobesSettings& o, const RobotLobesNames& n) {
  if (!(o.depth_max > 0) || !std::isfinite(o.depth_max)) throw UserError(n.depth_max + " must be a positive depth (m)");
  if (o.method != "sdm" && o.method != "fdm") throw UserError(n.method + " must be sdm or fdm, got '" + o.method + "'");
  if (o.along_path < 0 || o.along_path > 10000) throw UserError(n.along_path + " must be between 1 and 10000 poses");
  if (o.intervals < 2 || o.intervals > 10000) throw UserError(n.intervals + " must be between 2 and 10000");
  if (o.depth_steps < 1 || o.depth_steps > 100000) throw UserError(n.depth_steps + " must be between 1 and 100000");
  if (o.at_rpm < 0 || !std::isfinite(o.at_rpm)) throw UserError(n.at_rpm + " must be a positive spindle speed (rpm)");
  if (o.threads < 1 || o.threads > 1024) throw UserError(n.threads + " must be between 1 and 1024");
  if (o.spindle_speed_rpm.empty() || o.spindle_speed_rpm.size() > 100000)
    throw UserError(n.speeds + ": give 1 to 100000 spindle speeds");
  for (double r : o.spindle_speed_rpm)
    if (!(r > 0 && std::isfinite(r) && r <= 1e6))
      throw UserError(n.speeds + ": " + std::to_string(r) + " rpm is not in (0, 1e6] rpm");
}

RobotLobes robot_lobes(const std::string& case_file, const RobotLobesSettings& o) {
  using clock = std::chrono::steady_clock;
  check_robot_lobes_settings(o);
  RobotLobes r;
  const auto t_start = clock::now();
  CaseSpec cs = read_case_file(case_file);
  const MachiningSpec spec = read_machining(case_file);
  check_stability_case(spec);
  apply_to_case(spec, cs);
  const Model model = load_case_model(cs);
  const auto t_model = clock::now();
  r.poses = stability_poses(spec, cs, model, o.along_path, o.loop);
  const auto t_linear = clock::now();
  r.model_seconds = std::chrono::duration<double>(t_model - t_start).count();
  r.linearization_seconds = std::chrono::duration<double>(t_linear - t_model).count();
  r.chosen_rpm = o.at_rpm > 0 ? o.at_rpm : spec.milling->spindle_speed * 30 / M_PI;
  std::vector<double> speeds;
  for (double rpm : o.spindle_speed_rpm) speeds.push_back(rpm * M_PI / 30);
  const bool full = o.method == "fdm";
  r.dropped_growth = -std::numeric_limits<double>::infinity();
  for (const StabilityPose& p : r.poses) {
    r.dropped_states = std::max(r.dropped_states, p.dropped_states);
    r.dropped_growth = std::max(r.dropped_growth, p.dropped_growth);
    if (!p.cutting) {
      r.lobes.emplace_back();
      r.at_speed.push_back({std::nan(""), "no_cut"});
      continue;
    }
    ++r.cutting_poses;
    const auto t0 = clock::now();
    const std::clock_t c0 = std::clock();
    r.lobes.push_back(boundaries(p.problem, full, o.intervals, speeds, o.depth_max, o.depth_steps, o.threads));
    r.lobe_seconds += std::chrono::duration<double>(clock::now() - t0).count();
    r.lobe_cpu_seconds += double(std::clock() - c0) / CLOCKS_PER_SEC;
    r.at_speed.push_back(
        boundaries(p.problem, full, o.intervals, {r.chosen_rpm * M_PI / 30}, o.depth_max, o.depth_steps, 1)[0]);
  }
  return r;
}

}  // namespace robomill::machining
