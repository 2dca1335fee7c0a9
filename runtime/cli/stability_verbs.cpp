// robomill stability CASE.toml --speeds A:B:N --depth-max D [--along-path K] [--method sdm|fdm]
//   [--controller continuous|sampled|none] [--at-rpm S] --out DIR
// Pose-dependent stability lobes of a robot milling case: the closed loop linearized at the case's
// initial pose or at K set points along its path (machining/robot_stability.hpp), each pose's lobes
// by semi- or full discretization. DIR/lobes.csv (per pose, per speed), DIR/along_path.csv (per
// pose: where, the cut's geometry and the critical depth at one speed), DIR/modes.csv (the closed
// loop's eigenvalues per pose), DIR/stability.png.
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli/verbs.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "machining/robot_lobes.hpp"

namespace robomill::cli {
namespace {
namespace fs = std::filesystem;
using namespace robomill::milling;

struct StabilityOptions {
  std::string case_file, speeds = "4000:16000:101", method = "sdm", controller = "continuous", out = "results/stability";
  double depth_max = 0, at_rpm = 0;
  int along_path = 0, intervals = 40, depth_steps = 25, threads = 2;
  bool quiet = false, along_path_given = false;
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

void run_stability(const StabilityOptions& o) {
  using clock = std::chrono::steady_clock;
  machining::RobotLobesSettings settings;
  settings.depth_max = o.depth_max, settings.method = o.method, settings.along_path = o.along_path;
  settings.intervals = o.intervals, settings.depth_steps = o.depth_steps, settings.at_rpm = o.at_rpm;
  settings.threads = o.threads;
  machining::RobotLobesNames flags{"--depth-max", "--method", "--along-path", "--intervals",
                                   "--depth-steps", "--at-rpm", "--speeds", "--threads"};
  // 0 is the default (the initial pose only), not a count a user may give
  if (o.along_path_given && o.along_path < 1) throw UserError("--along-path must be between 1 and 10000 poses");
  settings.spindle_speed_rpm = {1.0};  // the flags' own checks first, then the speeds'
  check_robot_lobes_settings(settings, flags);
  const std::vector<double> rpm = parse_rpm(o.speeds);
  settings.spindle_speed_rpm = rpm;
  settings.loop.controller = machining::parse_controller_model(o.controller);

  const auto t_start = clock::now();
  const machining::RobotLobes r = machining::robot_lobes(o.case_file, settings);

  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) throw UserError(o.out + ": cannot create the output directory (" + ec.message() + ")");

  std::ostringstream lobes, along, modes;
  lobes.precision(10);
  along.precision(10);
  modes.precision(10);
  modes << "pose,time_s,frequency_hz,damping_ratio,real_per_s\n";
  lobes << "pose,time_s,spindle_speed_rpm,critical_depth_m,bifurcation\n";
  along << "pose,time_s,x_m,y_m,z_m,feed_x,feed_y,phi_start_deg,phi_exit_deg,states,spindle_speed_rpm,"
           "critical_depth_m,bifurcation\n";
  for (size_t k = 0; k < r.poses.size(); ++k) {
    const machining::StabilityPose& p = r.poses[k];
    // The closed loop's own modes (no cut): frequency and damping of each eigenvalue pair.
    const Eigen::VectorXcd lambda = Eigen::EigenSolver<Eigen::MatrixXd>(p.loop.A, false).eigenvalues();
    for (Eigen::Index i = 0; i < lambda.size(); ++i) {
      if (lambda[i].imag() < 0) continue;
      const double w = std::abs(lambda[i]);
      modes << k << ',' << p.time << ',' << lambda[i].imag() / (2 * M_PI) << ',' << (w > 0 ? -lambda[i].real() / w : 0.0)
            << ',' << lambda[i].real() << '\n';
    }
    for (size_t i = 0; i < rpm.size(); ++i) {
      lobes << k << ',' << p.time << ',' << rpm[i] << ',';
      if (p.cutting) lobes << r.lobes[k][i].depth << ',' << r.lobes[k][i].kind << '\n';
      else lobes << "nan,no_cut\n";
    }
    along << k << ',' << p.time << ',' << p.setpoint.x() << ',' << p.setpoint.y() << ',' << p.setpoint.z() << ','
          << p.feed.x() << ',' << p.feed.y() << ',' << p.phi_start * 180 / M_PI << ',' << p.phi_exit * 180 / M_PI << ','
          << p.problem.system.states() << ',' << r.chosen_rpm << ',';
    if (p.cutting) along << r.at_speed[k].depth << ',' << r.at_speed[k].kind << '\n';
    else along << "nan,no_cut\n";
  }
  if (!o.quiet && r.dropped_states > 0)
    std::fprintf(stderr, "stability: %d states of the loop neither feel the cutting force nor move the tool point in the "
                 "cutting plane; left out of the lobes\n", r.dropped_states);
  if (r.dropped_growth > 0)
    std::fprintf(stderr, "warning: some of those states grow by themselves (real part %.3g 1/s): the robot's loop is "
                 "unstable without cutting\n", r.dropped_growth);
  const fs::path lobes_csv = fs::path(o.out) / "lobes.csv", along_csv = fs::path(o.out) / "along_path.csv";
  write_file_atomically(lobes_csv.string(), lobes.str());
  write_file_atomically(along_csv.string(), along.str());
  write_file_atomically((fs::path(o.out) / "modes.csv").string(), modes.str());
  const auto t_end = clock::now();
  if (!o.quiet) {
    const double per_pose = r.cutting_poses ? r.lobe_seconds / r.cutting_poses : 0;
    std::fprintf(stderr,
                 "stability: %zu poses (%d cutting), %d states, %s with %d intervals, %zu speeds x %d depth steps + "
                 "bisection on %d threads\n"
                 "stability: model %.3f s, linearization %.3f s, lobes %.3f s (%.3f s per pose, %.3f s of CPU), total %.3f s\n",
                 r.poses.size(), r.cutting_poses, r.poses.empty() ? 0 : r.poses[0].problem.system.states(),
                 o.method.c_str(), o.intervals, rpm.size(), o.depth_steps, o.threads, r.model_seconds,
                 r.linearization_seconds, r.lobe_seconds, per_pose, r.lobe_cpu_seconds,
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
  s->callback([o, s] {
    o->along_path_given = s->count("--along-path") > 0;
    run_stability(*o);
  });
}

}  // namespace robomill::cli
