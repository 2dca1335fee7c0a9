// [milling.tool_modes] in the time-domain robot run (machining/tool_modes.hpp), against
// independent references: the closed-form responses of a mass-spring-damper (the block's exact
// step), `robomill mill`'s modal tool on the same cut (a second method: the modes as a Model
// integrated by the trapezoidal rule), the free vibration's analytic frequency and damping, and
// the series lobe of `robomill stability` (SDM on the linearized loop with the modes appended).
#include "machining/tool_modes.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <regex>

#include "machining/robot_lobes.hpp"
#include "machining/robot_machining.hpp"
#include "milling/mill_run.hpp"
#include "simulate/simulation.hpp"
#include "test_support.hpp"
#include "loaded_case.hpp"

using namespace robomill;
namespace fs = std::filesystem;

namespace {
using test::source;

// A copy of a case file with lines replaced (regex -> text) in `dir`.
std::string edited(const std::string& from, const fs::path& dir, const std::string& name,
                   const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = test::read_text(from);
  for (const auto& [pattern, with] : edits) {
    const std::string before = text;
    text = std::regex_replace(text, std::regex(pattern), with);
    REQUIRE(text != before);
  }
  const fs::path out = dir / name;
  std::ofstream(out) << text;
  return out.string();
}

struct Run {
  SimulationSummary summary;
  std::map<std::string, double> values;
  test::CsvTable rows;
};

Run run_robot(const std::string& file, const fs::path& out) {
  const test::LoadedCase c = test::load_case(file);
  machining::RobotMachining job(c.machining, c.spec, c.model);
  Run r;
  r.summary = run_simulation(c.spec, c.model, out.string(), job.inputs(), &job);
  for (const auto& [key, value] : job.summary_values()) r.values[key] = value;
  r.rows = test::read_csv(out / "timeseries.csv");
  return r;
}

std::vector<double> column(const test::CsvTable& t, const std::string& name, size_t every = 1) {
  std::vector<double> v;
  for (size_t i = 0; i < t.rows.size(); i += every) v.push_back(t.number(i, name));
  return v;
}

// RMS of a - b over RMS of b.
double relative_rms(const std::vector<double>& a, const std::vector<double>& b) {
  REQUIRE(a.size() == b.size());
  double d = 0, n = 0;
  for (size_t i = 0; i < a.size(); ++i) d += (a[i] - b[i]) * (a[i] - b[i]), n += b[i] * b[i];
  return std::sqrt(d / n);
}

// A mode's closed-form response from rest to a force f(t) = f0 + r t (N, N/s) at time t: the
// particular solution (f0 + r t)/k - r c / k^2 plus the free vibration that starts it at rest.
double forced_response(const milling::Mode& m, double f0, double r, double t) {
  const double wn = m.natural_frequency(), zeta = m.damping / (2 * m.mass * wn), s = zeta * wn;
  const double wd = wn * std::sqrt(1 - zeta * zeta), k = m.stiffness;
  const double p0 = f0 / k - r * m.damping / (k * k), p1 = r / k;  // q_p(0), q_p'(0)
  const double A = -p0, B = (-p1 + s * A) / wd;                     // q_h(0) = -p0, q_h'(0) = -p1
  return (f0 + r * t) / k - r * m.damping / (k * k) + std::exp(-s * t) * (A * std::cos(wd * t) + B * std::sin(wd * t));
}

// Damped frequency (Hz) and damping ratio of uniformly sampled free vibration, by linear
// prediction y_n = a1 y_n-1 + a2 y_n-2 (least squares): the roots of z^2 - a1 z - a2 are e^{lambda dt}.
std::pair<double, double> ring_down(const std::vector<double>& y, double dt) {
  Eigen::MatrixXd A(y.size() - 2, 2);
  Eigen::VectorXd b(y.size() - 2);
  for (size_t n = 2; n < y.size(); ++n) A(n - 2, 0) = y[n - 1], A(n - 2, 1) = y[n - 2], b[n - 2] = y[n];
  const Eigen::Vector2d a = A.colPivHouseholderQr().solve(b);
  const std::complex<double> z = 0.5 * (a[0] + std::sqrt(std::complex<double>(a[0] * a[0] + 4 * a[1])));
  const std::complex<double> lambda = std::log(z) / dt;
  const double wn = std::abs(lambda);
  return {std::abs(lambda.imag()) / (2 * M_PI), -lambda.real() / wn};
}
}  // namespace

TEST_CASE("the tool modes' step is exact: step, ramp and free vibration against the closed form", "[tool_modes]") {
  // Reference: the closed-form responses of m q'' + c q' + k q = f for a constant and a linearly
  // growing force from rest and the free vibration after a pulse, at steps of 4 to 8 per period
  // that change every step: the exact step map reproduces them to round-off (no period error, no
  // numerical damping), which no Newmark step does at these steps.
  milling::ModalDynamics md;
  milling::DirectedMode dm;
  dm.mode = milling::mode_from_modal(1500, 0.03, 2e7);
  dm.direction = Eigen::Vector3d(0.6, 0, 0.8);
  md.directed.push_back(dm);
  const milling::Mode& m = dm.mode;
  const double period = 1.0 / 1500;
  std::vector<double> steps;
  for (int i = 0; i < 120; ++i) steps.push_back(period / (4 + (i * 7) % 5));  // 4 to 8 per period
  const Eigen::Vector3d F(120, -40, 90);  // N; along the direction 0.6 * 120 + 0.8 * 90 = 144 N
  const double f = dm.direction.dot(F);

  SECTION("a constant force from rest, and the deflection map before each accept") {
    machining::SeriesToolModes modes(md);
    modes.start(0, F);
    double t = 0, worst = 0, worst_map = 0;
    for (double h : steps) {
      Eigen::Vector3d a;
      Eigen::Matrix3d G;
      modes.deflection_map(t + h, a, G);
      const Eigen::Vector3d predicted = a + G * F;
      t += h;
      modes.accept(t, F);
      worst_map = std::max(worst_map, (predicted - modes.deflection()).norm());
      worst = std::max(worst, std::abs(modes.displacements()[0] - forced_response(m, f, 0, t)));
    }
    INFO("static deflection " << f / m.stiffness << " m, worst error " << worst << " m");
    CHECK(worst <= 1e-12 * f / m.stiffness);  // round-off of the 7 um static deflection
    CHECK(worst_map <= 1e-20);
    CHECK((modes.deflection() - dm.direction * modes.displacements()[0]).norm() == 0.0);
  }
  SECTION("a force growing linearly from zero") {
    machining::SeriesToolModes modes(md);
    modes.start(0, Eigen::Vector3d::Zero());
    const double rate = 2e5;  // N/s along the direction
    double t = 0, worst = 0, scale = 0;
    for (double h : steps) {
      t += h;
      modes.accept(t, dm.direction * rate * t);
      const double q = forced_response(m, 0, rate, t);
      worst = std::max(worst, std::abs(modes.displacements()[0] - q)), scale = std::max(scale, std::abs(q));
    }
    INFO("worst error " << worst << " m of " << scale << " m");
    CHECK(worst <= 1e-12 * scale);
  }
  SECTION("the free vibration after a pulse") {
    machining::SeriesToolModes modes(md);
    modes.start(0, Eigen::Vector3d::Zero());
    double t = steps[0];
    modes.accept(t, F);  // a pulse over two steps
    t += steps[1];
    modes.accept(t, Eigen::Vector3d::Zero());
    const double q1 = modes.displacements()[0], v1 = modes.rates()[0], t1 = t;
    const double wn = m.natural_frequency(), zeta = 0.03, s = zeta * wn, wd = wn * std::sqrt(1 - zeta * zeta);
    double worst = 0, scale = 0;
    for (size_t i = 2; i < steps.size(); ++i) {
      t += steps[i];
      modes.accept(t, Eigen::Vector3d::Zero());
      const double tau = t - t1;
      const double q = std::exp(-s * tau) * (q1 * std::cos(wd * tau) + (v1 + s * q1) / wd * std::sin(wd * tau));
      worst = std::max(worst, std::abs(modes.displacements()[0] - q)), scale = std::max(scale, std::abs(q));
    }
    INFO("after " << (t - t1) / period << " periods: worst error " << worst << " m of " << scale << " m");
    CHECK(scale > 0);
    CHECK(worst <= 1e-12 * scale);
  }
}

TEST_CASE("the step a run takes must resolve the fastest tool mode", "[tool_modes]") {
  // Reference: the rule's arithmetic: 1600 Hz at 7200 rpm needs 8 * 1600 / 120 = 106.7 steps per
  // revolution, 107 or more.
  milling::ModalDynamics md;
  md.x.push_back(milling::mode_from_modal(1600, 0.03, 2e7));
  const double speed = 7200 * M_PI / 30, revolution = 2 * M_PI / speed;
  CHECK(machining::tool_mode_step_problem(md, revolution / 107, speed).empty());
  const std::string problem = machining::tool_mode_step_problem(md, revolution / 106, speed);
  CHECK(problem.find("7.95 steps per period of the 1600 Hz tool mode") != std::string::npos);
  CHECK(problem.find("steps_per_revolution = 107 or more") != std::string::npos);
}

TEST_CASE("a rigidly clamped robot with tool modes mills as robomill mill's modal tool", "[tool_modes][machining]") {
  // Reference: `robomill mill` on the same cut (tests/data/tool_modes/clamped_cut_mill.toml: the
  // same two modes, one along x, one in 3-D, as its [dynamics], the same path, tool, coefficients,
  // workpiece and surface), a second method: the modes a Model integrated by the trapezoidal rule
  // inside its Newton iteration. The robot (tests/models/clamped_carriage.toml) does not yield, so
  // its tip is the path plus the tool modes. The mill run at 2000 steps per revolution is the
  // reference; the robot runs at 500 (the case) and 2000.
  const fs::path dir = test::scratch_dir("tool_modes_clamped");
  const std::string model = source("tests/models/clamped_carriage.toml");
  const std::string robot500 = edited(source("tests/data/tool_modes/clamped_cut.toml"), dir, "robot500.toml",
                                      {{"\\.\\./\\.\\./models/clamped_carriage\\.toml", model}});
  const std::string robot2000 = edited(robot500, dir, "robot2000.toml",
                                       {{"steps_per_revolution = 500", "steps_per_revolution = 2000"},
                                        {"output_step = 1\\.2e-5", "output_step = 3e-6"}});
  const std::string mill2000 = edited(source("tests/data/tool_modes/clamped_cut_mill.toml"), dir, "mill2000.toml",
                                      {{"steps_per_revolution = 30", "steps_per_revolution = 2000"}});
  const milling::MillRunStatus mill = milling::mill_case_file(mill2000, (dir / "mill").string(), false, nullptr);
  REQUIRE(mill.status == "complete");
  CHECK(mill.verdict == "stable");
  const test::CsvTable reference = test::read_csv(dir / "mill" / "timeseries.csv");
  const Run coarse = run_robot(robot500, dir / "robot500"), fine = run_robot(robot2000, dir / "robot2000");
  REQUIRE(coarse.summary.status == "complete");
  REQUIRE(fine.summary.status == "complete");
  REQUIRE(reference.rows.size() == 200001);
  REQUIRE(coarse.rows.rows.size() == 50001);
  REQUIRE(fine.rows.rows.size() == 200001);
  CHECK(coarse.values.at("chatter") == 0.0);
  for (const auto& [robot, mill_column] : std::vector<std::pair<std::string, std::string>>{
           {"Fx", "Fx_N"}, {"Fy", "Fy_N"}, {"tool_deflection_x", "deflection_x_m"}, {"tool_deflection_y", "deflection_y_m"},
           {"cut_x", "tool_x_m"}}) {
    const double e500 = relative_rms(column(coarse.rows, robot), column(reference, mill_column, 4));
    const double e2000 = relative_rms(column(fine.rows, robot), column(reference, mill_column));
    std::printf("clamped robot with tool modes against mill: %s rms difference %.3g (500 steps/rev), %.3g (2000)\n",
                robot.c_str(), e500, e2000);
    CHECK(e500 < 1e-2);
    CHECK(e2000 < 3e-3);
  }
}

TEST_CASE("after the cut the tool modes ring at their frequency and damping", "[tool_modes][machining]") {
  // Reference: analytic, a mode's free vibration e^{-zeta wn t} cos(wn sqrt(1 - zeta^2) t). The
  // clamped cut leaves a workpiece 8 mm wide at 0.38 s; at 63 steps per revolution (8.07 per
  // period of the 1300 Hz mode, the run's least) each mode's row is fitted by linear prediction
  // over the 20 ms after the cut.
  const fs::path dir = test::scratch_dir("tool_modes_ring");
  const std::string file = edited(source("tests/data/tool_modes/clamped_cut.toml"), dir, "ring.toml",
                                  {{"\\.\\./\\.\\./models/clamped_carriage\\.toml", source("tests/models/clamped_carriage.toml")},
                                   {"steps_per_revolution = 500", "steps_per_revolution = 63"},
                                   {"output_step = 1\\.2e-5", "output_step = 9.523809523809524e-5"},
                                   {"width = 0\\.1,", "width = 0.008,"}});
  const Run r = run_robot(file, dir / "run");
  REQUIRE(r.summary.status == "complete");
  size_t exit = 0;
  for (size_t i = 0; i < r.rows.rows.size(); ++i)
    if (r.rows.number(i, "chip_thickness_max") > 0) exit = i + 1;
  const double dt = r.rows.number(1, "t") - r.rows.number(0, "t");
  INFO("the cut ends at " << r.rows.number(exit, "t") << " s");
  REQUIRE(r.rows.number(exit, "t") > 0.35);
  REQUIRE(r.rows.number(exit, "t") < 0.45);
  const std::vector<std::pair<double, double>> modes = {{1000, 0.02}, {1300, 0.03}};
  for (size_t k = 0; k < modes.size(); ++k) {
    const std::vector<double> all = column(r.rows, "tool_mode_" + std::to_string(k + 1));
    const std::vector<double> y(all.begin() + long(exit) + 1, all.begin() + long(exit) + 1 + long(0.02 / dt));
    const auto [fd, zeta] = ring_down(y, dt);
    const double expected_fd = modes[k].first * std::sqrt(1 - modes[k].second * modes[k].second);
    std::printf("tool mode %zu rings at %.10g Hz (analytic %.10g), damping ratio %.8g (%.8g)\n", k + 1, fd, expected_fd, zeta,
                modes[k].second);
    CHECK(fd == Approx(expected_fd).epsilon(1e-6));
    CHECK(zeta == Approx(modes[k].second).epsilon(1e-5));
  }
}

TEST_CASE("the KR500 slot with tool modes chatters above their series lobe and not below it",
          "[tool_modes][kr500][machining][chatter]") {
  // Reference: `robomill stability` (SDM on the arm's linearized closed loop with the tool modes in
  // series, --along-path 5) at the case's 7200 rpm, computed 2.37 mm all along the path (the arm
  // alone: 15 mm). The whole case (cases/kr500/slot_tool_modes_al7075.toml, 3 mm: 1.26 x the lobe)
  // and copies at 0.5 and 1.5 x the lobe (the box's top face moved with the depth) are run in the
  // time domain: stable below, chatter above, each with confidence above 0.75 as the robot_chatter
  // tests ask; the chatter is at the tool modes (1.5-1.6 kHz), away from the tooth harmonics.
  const std::string file = source("cases/kr500/slot_tool_modes_al7075.toml");
  machining::RobotLobesSettings s;
  s.spindle_speed_rpm = {7200};
  s.depth_max = 0.03;
  s.along_path = 5;
  const machining::RobotLobes lobes = machining::robot_lobes(file, s);
  double lowest = INFINITY, highest = 0;
  for (size_t k = 0; k < lobes.poses.size(); ++k) {
    if (!lobes.poses[k].cutting) continue;
    lowest = std::min(lowest, lobes.at_speed[k].depth), highest = std::max(highest, lobes.at_speed[k].depth);
    CHECK(lobes.at_speed[k].kind == "hopf");
  }
  CHECK(lowest == Approx(2.37e-3).margin(0.01e-3));
  CHECK(highest == Approx(lowest).epsilon(0.01));
  const fs::path dir = test::scratch_dir("tool_modes_kr500");
  for (double factor : {0.5, 1.5, 3e-3 / lowest}) {
    const double depth = factor * lowest;
    char ap[64], top[64];
    std::snprintf(ap, sizeof ap, "axial_depth = %.17g ", depth);
    std::snprintf(top, sizeof top, "%.17g]", 1.162989840 + depth);  // the top face `depth` above the tip
    const std::string run_file = edited(file, dir, "slot_" + std::to_string(factor) + ".toml",
                                        {{"axial_depth = 3e-3 ", ap}, {"1\\.165989840\\]", top}});
    const Run r = run_robot(run_file, dir / ("run_" + std::to_string(factor)));
    INFO(factor << " x the lobe (" << depth << " m): metric " << r.values.at("chatter_metric") << ", confidence "
                << r.values.at("chatter_confidence"));
    REQUIRE(r.summary.status == "complete");
    CHECK(r.values.at("chatter") == (factor > 1 ? 1.0 : 0.0));
    CHECK(r.values.at("chatter_confidence") > 0.75);
    // the tip's largest vibration from 1.5 s on (in the cut), 1-3 kHz in 1 Hz steps, Hann window
    std::vector<double> t, x;
    for (size_t i = 0; i < r.rows.rows.size(); ++i)
      if (r.rows.number(i, "t") >= 1.5) t.push_back(r.rows.number(i, "t")), x.push_back(r.rows.number(i, "tool_deflection_y"));
    double mean = 0, best = 0, dominant = 0;
    for (double v : x) mean += v / double(x.size());
    for (double f = 1000; f <= 3000; f += 1) {
      std::complex<double> a = 0;
      for (size_t k = 0; k < x.size(); ++k)
        a += (0.5 - 0.5 * std::cos(2 * M_PI * double(k) / double(x.size() - 1))) * (x[k] - mean) * std::polar(1.0, -2 * M_PI * f * t[k]);
      if (std::abs(a) > best) best = std::abs(a), dominant = f;
    }
    std::printf("kr500 slot with tool modes at %.3g x the lobe: chatter %g, dominant vibration %g Hz\n", factor,
                r.values.at("chatter"), dominant);
    if (factor > 1) {
      CHECK(dominant > 1500);
      CHECK(dominant < 1650);
      CHECK(std::abs(dominant / 240 - std::round(dominant / 240)) * 240 > 20);  // not a tooth harmonic
    }
  }
}
