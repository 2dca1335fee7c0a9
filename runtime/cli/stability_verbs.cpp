// robomill stability CASE.toml --speeds A:B:N --depth-max D [--along-path K] [--method sdm|fdm]
//   [--controller continuous|sampled|none] [--at-rpm S] --out DIR
// Pose-dependent stability lobes of a robot milling case: the closed loop linearized at the case's
// initial pose or at K set points along its path (machining/robot_stability.hpp), each pose's lobes
// by semi- or full discretization. DIR/lobes.csv (per pose, per speed), DIR/along_path.csv (per
// pose: where, the cut's geometry and the critical depth at one speed), DIR/modes.csv (the closed
// loop's eigenvalues per pose), DIR/stability.png.
#include <atomic>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <ctime>
#include <limits>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <mutex>
#include <thread>

#include "cli/verbs.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "machining/robot_stability.hpp"
#include "simulate/case_file.hpp"

namespace robomill::cli {
namespace {
namespace fs = std::filesystem;
using namespace robomill::milling;

struct StabilityOptions {
  std::string case_file, speeds = "4000:16000:101", method = "sdm", controller = "continuous", out = "results/stability";
  double depth_max = 0, at_rpm = 0;
  int along_path = 0, intervals = 40, depth_steps = 25, threads = 2;
  bool quiet = false;
};

std::vector<double> parse_rpm(const std::string& spec) {
  double a, b;
  int n;
  char c1, c2;
  std::istringstream in(spec);
  if (!(in >> a >> c1 >> b >> c2 >> n) || c1 != ':' || c2 != ':' || !(in >> std::ws).eof() || !(a > 0) ||
      !(b >= a) || !std::isfinite(b) || n < 1 || n > 100000 || (n > 1 && b == a))
    throw UserError("--speeds must be FIRST:LAST:COUNT in rpm with 0 < FIRST < LAST (or FIRST = LAST and COUNT 1), "
                    "COUNT at most 100000, got '" + spec + "'");
  std::vector<double> out;
  for (int i = 0; i < n; ++i) out.push_back(n == 1 ? a : a + (b - a) * i / (n - 1));
  return out;
}

struct Boundary {
  double depth = 0;
  std::string kind = "none";  // hopf, flip; none: stable up to depth_max
};

// The first crossing of |mu| = 1 on a grid of depths from 0, refined by bisection: a lobe that
// closes again above (an island) does not hide the lower boundary.
Boundary boundary(DelayMapStability& ws, double depth_max, int steps) {
  Boundary b;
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

// Boundaries at each speed (rad/s), threads over the speeds, one workspace each.
std::vector<Boundary> boundaries(const StabilityProblem& p, bool full, int intervals, const std::vector<double>& speeds,
                                 double depth_max, int steps, int threads) {
  std::vector<Boundary> out(speeds.size());
  auto make = [&]() -> std::unique_ptr<DelayMapStability> {
    if (full) return std::make_unique<FdmWorkspace>(p, FdmSettings{intervals});
    return std::make_unique<SdmWorkspace>(p, SdmSettings{intervals});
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
        out[i] = boundary(*ws, depth_max, steps);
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

void run_stability(const StabilityOptions& o) {
  using clock = std::chrono::steady_clock;
  if (!(o.depth_max > 0) || !std::isfinite(o.depth_max)) throw UserError("--depth-max must be a positive depth (m)");
  if (o.method != "sdm" && o.method != "fdm") throw UserError("--method must be sdm or fdm, got '" + o.method + "'");
  if (o.along_path < 0 || o.along_path > 10000) throw UserError("--along-path must be between 1 and 10000 poses");
  if (o.intervals < 2 || o.intervals > 10000) throw UserError("--intervals must be between 2 and 10000");
  if (o.depth_steps < 1 || o.depth_steps > 100000) throw UserError("--depth-steps must be between 1 and 100000");
  if (o.at_rpm < 0 || !std::isfinite(o.at_rpm)) throw UserError("--at-rpm must be a positive spindle speed (rpm)");
  const std::vector<double> rpm = parse_rpm(o.speeds);
  machining::LoopSettings settings;
  settings.controller = machining::parse_controller_model(o.controller);

  const auto t_start = clock::now();
  CaseSpec cs = read_case_file(o.case_file);
  const machining::MachiningSpec spec = machining::read_machining(o.case_file);
  machining::check_stability_case(spec);
  machining::apply_to_case(spec, cs);
  const Model model = load_case_model(cs);
  const auto t_model = clock::now();
  const std::vector<machining::StabilityPose> poses =
      machining::stability_poses(spec, cs, model, o.along_path, settings);
  const auto t_linear = clock::now();
  const double chosen_rpm = o.at_rpm > 0 ? o.at_rpm : spec.milling->spindle_speed * 30 / M_PI;

  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) throw UserError(o.out + ": cannot create the output directory (" + ec.message() + ")");

  std::vector<double> speeds;
  for (double r : rpm) speeds.push_back(r * M_PI / 30);
  std::ostringstream lobes, along, modes;
  lobes.precision(10);
  along.precision(10);
  modes.precision(10);
  modes << "pose,time_s,frequency_hz,damping_ratio,real_per_s\n";
  lobes << "pose,time_s,spindle_speed_rpm,critical_depth_m,bifurcation\n";
  along << "pose,time_s,x_m,y_m,z_m,feed_x,feed_y,phi_start_deg,phi_exit_deg,states,spindle_speed_rpm,"
           "critical_depth_m,bifurcation\n";
  double lobe_seconds = 0, lobe_cpu = 0;
  int cutting = 0;
  for (size_t k = 0; k < poses.size(); ++k) {
    const machining::StabilityPose& p = poses[k];
    // The closed loop's own modes (no cut): frequency and damping of each eigenvalue pair.
    const Eigen::VectorXcd lambda = Eigen::EigenSolver<Eigen::MatrixXd>(p.loop.A, false).eigenvalues();
    for (Eigen::Index i = 0; i < lambda.size(); ++i) {
      if (lambda[i].imag() < 0) continue;
      const double w = std::abs(lambda[i]);
      modes << k << ',' << p.time << ',' << lambda[i].imag() / (2 * M_PI) << ',' << (w > 0 ? -lambda[i].real() / w : 0.0)
            << ',' << lambda[i].real() << '\n';
    }
    std::vector<Boundary> b(rpm.size()), at(1);
    if (p.cutting) {
      ++cutting;
      const auto t0 = clock::now();
      const std::clock_t c0 = std::clock();
      b = boundaries(p.problem, o.method == "fdm", o.intervals, speeds, o.depth_max, o.depth_steps, o.threads);
      lobe_seconds += std::chrono::duration<double>(clock::now() - t0).count();
      lobe_cpu += double(std::clock() - c0) / CLOCKS_PER_SEC;
      at = boundaries(p.problem, o.method == "fdm", o.intervals, {chosen_rpm * M_PI / 30}, o.depth_max, o.depth_steps, 1);
    }
    for (size_t i = 0; i < rpm.size(); ++i) {
      lobes << k << ',' << p.time << ',' << rpm[i] << ',';
      if (p.cutting) lobes << b[i].depth << ',' << b[i].kind << '\n';
      else lobes << "nan,no_cut\n";
    }
    along << k << ',' << p.time << ',' << p.setpoint.x() << ',' << p.setpoint.y() << ',' << p.setpoint.z() << ','
          << p.feed.x() << ',' << p.feed.y() << ',' << p.phi_start * 180 / M_PI << ',' << p.phi_exit * 180 / M_PI << ','
          << p.problem.system.states() << ',' << chosen_rpm << ',';
    if (p.cutting) along << at[0].depth << ',' << at[0].kind << '\n';
    else along << "nan,no_cut\n";
  }
  int dropped = 0;
  double growth = -std::numeric_limits<double>::infinity();
  for (const auto& p : poses) dropped = std::max(dropped, p.dropped_states), growth = std::max(growth, p.dropped_growth);
  if (!o.quiet && dropped > 0)
    std::fprintf(stderr, "stability: %d states of the loop neither feel the cutting force nor move the tool point in the "
                 "cutting plane; left out of the lobes\n", dropped);
  if (growth > 0)
    std::fprintf(stderr, "warning: some of those states grow by themselves (real part %.3g 1/s): the robot's loop is "
                 "unstable without cutting\n", growth);
  const fs::path lobes_csv = fs::path(o.out) / "lobes.csv", along_csv = fs::path(o.out) / "along_path.csv";
  write_file_atomically(lobes_csv.string(), lobes.str());
  write_file_atomically(along_csv.string(), along.str());
  write_file_atomically((fs::path(o.out) / "modes.csv").string(), modes.str());
  const auto t_end = clock::now();
  if (!o.quiet) {
    const double per_pose = cutting ? lobe_seconds / cutting : 0;
    std::fprintf(stderr,
                 "stability: %zu poses (%d cutting), %d states, %s with %d intervals, %zu speeds x %d depth steps + "
                 "bisection on %d threads\n"
                 "stability: model %.3f s, linearization %.3f s, lobes %.3f s (%.3f s per pose, %.3f s of CPU), total %.3f s\n",
                 poses.size(), cutting, poses.empty() ? 0 : poses[0].problem.system.states(), o.method.c_str(),
                 o.intervals, rpm.size(), o.depth_steps, o.threads,
                 std::chrono::duration<double>(t_model - t_start).count(),
                 std::chrono::duration<double>(t_linear - t_model).count(), lobe_seconds, per_pose, lobe_cpu,
                 std::chrono::duration<double>(t_end - t_start).count());
  }
  const fs::path png = fs::path(o.out) / "stability.png";
  if (run_tool_script("plot_stability.py", {lobes_csv.string(), along_csv.string(), png.string()}) != 0)
    std::cerr << "warning: plot_stability.py failed; " << png.string() << " was not written\n";
  std::cout << "wrote " << lobes_csv.string() << " and " << along_csv.string() << "\n";
}

}  // namespace

void add_stability_verbs(CLI::App& app) {
  auto o = std::make_shared<StabilityOptions>();
  CLI::App* s = app.add_subcommand(
      "stability", "Stability lobes of a robot milling case at its pose or along its path (linearized closed loop)");
  s->add_option("case", o->case_file, "robot milling case file (TOML)")->required()->check(CLI::ExistingFile);
  s->add_option("--speeds", o->speeds, "FIRST:LAST:COUNT spindle speeds in rpm");
  s->add_option("--depth-max", o->depth_max, "largest axial depth considered (m)")->required();
  s->add_option("--along-path", o->along_path, "poses sampled along the set point's path (default: the initial pose)");
  s->add_option("--method", o->method, "sdm (semi-discretization) or fdm (full discretization)");
  s->add_option("--controller", o->controller,
                "the PID in the loop: continuous (the law as written), sampled (the discrete filter's pole and the "
                "hold's half-sample delay) or none");
  s->add_option("--at-rpm", o->at_rpm, "spindle speed of along_path.csv (default: the case's)");
  s->add_option("--intervals", o->intervals, "discretization intervals per tooth period");
  s->add_option("--depth-steps", o->depth_steps, "depths scanned from 0 before the bisection");
  s->add_option("--threads", o->threads, "threads over the speeds");
  s->add_option("--out", o->out, "output directory (lobes.csv, along_path.csv, modes.csv, stability.png)");
  s->add_flag("--quiet", o->quiet, "no timing on stderr");
  s->callback([o] { run_stability(*o); });
}

}  // namespace robomill::cli
