#include "milling/case_lobes.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace robomill::milling {

LobesPlan plan_lobes(const std::string& case_file, const std::vector<double>& rpm, double depth_max,
                     const std::string& method, const LobesArgumentNames& names, const std::string& frf_file) {
  LobesPlan plan;
  if (method == "zoa")
    plan.method = LobesMethod::zoa;
  else if (method == "sdm")
    plan.method = LobesMethod::sdm;
  else if (method == "fdm")
    plan.method = LobesMethod::fdm;
  else if (method == "time-domain")
    plan.method = LobesMethod::time_domain;
  else
    throw UserError(names.method + " must be time-domain, sdm, fdm or zoa, got '" + method + "'");
  plan.method_name = method;
  if (!(depth_max > 0 && std::isfinite(depth_max))) throw UserError(names.depth_max + " must be positive (m)");
  if (rpm.empty()) throw UserError(names.speeds + ": give at least one spindle speed");
  if (rpm.size() > size_t(max_lobe_speeds))
    throw UserError(names.speeds + ": " + std::to_string(rpm.size()) + " spindle speeds, at most " +
                    std::to_string(max_lobe_speeds));
  for (double n : rpm)
    if (!(n > 0 && std::isfinite(n) && n <= 1e6))
      throw UserError(names.speeds + ": " + std::to_string(n) + " rpm is not in (0, 1e6] rpm");
  plan.milling_case = read_milling_case(case_file);
  plan.spindle_speed_rpm = rpm;
  plan.depth_max = depth_max;
  const MillingCase& c = plan.milling_case;
  if (plan.method == LobesMethod::time_domain) {
    if (depth_max > 1) throw UserError(names.depth_max + " must be at most 1 m");
    plan.time_domain = time_domain_settings(c), plan.cut = straight_cut(c);
    // each of its simulations is bounded as a `mill` run of the cut is (steps, surface grid); the
    // slowest speed takes the most steps, the deepest cut the most discs
    MillingCase slowest = c;
    slowest.has_path = false;
    slowest.duration = 0;
    slowest.spindle_speed = *std::min_element(rpm.begin(), rpm.end()) * 2 * M_PI / 60;
    slowest.axial_depth = depth_max;
    mill_scenario(slowest);
  } else {
    plan.problem = stability_problem(c);
    if (plan.method != LobesMethod::zoa)
      check_real_modes(c.file, c.modes, c.mode_lines, plan.method == LobesMethod::sdm ? "SDM" : "FDM");
  }
  if (!frf_file.empty()) {
    if (plan.method != LobesMethod::zoa)
      throw UserError(names.frf + " works with " + names.method +
                      " zoa: a measured FRF is no state space (fit a modal set to it with robomill fit-modes for "
                      "sdm, fdm or time-domain)");
    plan.frf = read_frf_csv(frf_file);
  }
  return plan;
}

namespace {

// Calls block(first, count) over the speeds [0, n) a block at a time (each speed is independent
// of the others, and a block still spreads over the threads). Returns how many were done.
template <class Block>
size_t in_blocks(size_t n, int threads, const std::function<void(size_t, size_t)>& progress,
                 const std::function<bool()>& stop, const Block& block) {
  const size_t size = std::max<size_t>(2 * std::max(1, threads), (n + 49) / 50);
  size_t done = 0;
  for (size_t first = 0; first < n && !(stop && stop()); first += size) {
    block(first, std::min(size, n - first));
    done = std::min(n, first + size);
    if (progress) progress(done, n);
  }
  return done;
}

}  // namespace

CaseLobes run_lobes(const LobesPlan& plan, const std::function<void(size_t, size_t)>& progress,
                    const std::function<bool()>& stop) {
  const std::vector<double>& rpm = plan.spindle_speed_rpm;
  std::vector<double> speeds;  // rad/s
  for (double r : rpm) speeds.push_back(r * 2 * M_PI / 60);
  const size_t n = rpm.size();
  CaseLobes r;
  size_t done = n;
  if (plan.method == LobesMethod::zoa) {
    if (plan.frf) {  // the measured FRF itself, interpolated, over its band
      const MeasuredFrf& frf = *plan.frf;
      r.critical_depth = zoa_critical_depth(plan.problem, speeds, 2 * M_PI * frf.frequency_hz.front(),
                                            2 * M_PI * frf.frequency_hz.back(),
                                            [&](double w) { return in_plane_receptance(frf, w); });
    } else {
      r.critical_depth = zoa_critical_depth(plan.problem, speeds);
    }
    for (double& a : r.critical_depth) a = std::min(a, plan.depth_max);
    r.bifurcation.assign(n, "none");
    if (progress) progress(n, n);
  } else if (plan.method == LobesMethod::sdm || plan.method == LobesMethod::fdm) {
    for (int j = 0; j <= 100; ++j) r.depths.push_back(plan.depth_max * j / 100);
    const auto method = plan.method == LobesMethod::fdm ? DiscretizationMethod::full : DiscretizationMethod::semi;
    Eigen::MatrixXd radius(n, r.depths.size());
    Eigen::MatrixXi flip = Eigen::MatrixXi::Zero(n, r.depths.size());
    done = in_blocks(n, 2, progress, stop, [&](size_t first, size_t count) {
      const std::vector<double> block(speeds.begin() + first, speeds.begin() + first + count);
      Eigen::MatrixXi block_flip;
      radius.middleRows(first, count) =
          lobes_grid(plan.problem, method, plan.milling_case.sdm_intervals, block, r.depths, 2, &block_flip);
      flip.middleRows(first, count) = block_flip;
    });
    r.spectral_radius = radius.topRows(done);
    r.critical_depth = critical_depths_from_grid(r.spectral_radius, r.depths);
    for (size_t i = 0; i < done; ++i) {
      std::string kind = "none";
      for (int j = 0; j < radius.cols(); ++j)
        if (radius(i, j) >= 1) {
          kind = flip(i, j) ? "flip" : "hopf";
          break;
        }
      r.bifurcation.push_back(kind);
    }
  } else {
    const TimeDomainSettings& settings = *plan.time_domain;
    std::vector<ChatterVerdict> verdicts(n);
    r.critical_depth.resize(n);
    r.runs.resize(n);
    done = in_blocks(n, settings.threads, progress, stop, [&](size_t first, size_t count) {
      const std::vector<double> block(speeds.begin() + first, speeds.begin() + first + count);
      std::vector<ChatterVerdict> block_verdicts;
      std::vector<int> block_runs;
      const auto depths = time_domain_lobes(*plan.cut, block, plan.depth_max, settings, &block_verdicts, &block_runs);
      std::copy(depths.begin(), depths.end(), r.critical_depth.begin() + first);
      std::copy(block_verdicts.begin(), block_verdicts.end(), verdicts.begin() + first);
      std::copy(block_runs.begin(), block_runs.end(), r.runs.begin() + first);
    });
    r.critical_depth.resize(done);
    r.runs.resize(done);
    for (size_t i = 0; i < done; ++i) {
      r.metric.push_back(verdicts[i].metric);
      r.multiplier.push_back(verdicts[i].multiplier);
      r.bifurcation.push_back(r.critical_depth[i] >= plan.depth_max ? "none" : verdicts[i].kind);
    }
  }
  r.spindle_speed_rpm.assign(rpm.begin(), rpm.begin() + done);
  r.interrupted = done < n;
  return r;
}

}  // namespace robomill::milling
