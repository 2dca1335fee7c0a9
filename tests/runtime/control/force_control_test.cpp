// Force-aware control (control/force_control.hpp) on a linear 1-DOF plant: a carriage on a linear
// DC motor (tests/models/force_carriage.toml) against a spring wall, whose sampled-data solution
// is closed form; and the paper cases with force compensation instead of the spring.
#include "control/force_control.hpp"

#include <catch2/catch.hpp>
#include <unsupported/Eigen/MatrixFunctions>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "control/joint_controller.hpp"
#include "core/registry.hpp"
#include "integrators/generalized_alpha.hpp"
#include "machining/robot_machining.hpp"
#include "test_support.hpp"

using namespace robomill;
using namespace robomill::control;
namespace fs = std::filesystem;

namespace {
const double m = 2.0, Kf = 4.0, Kb = 4.0, Ra = 2.0;  // tests/models/force_carriage.toml

Model carriage() {
  ::setenv("ROBOMILL_CACHE", test::scratch_dir("force_cache").string().c_str(), 1);
  return load_model(std::string(ROBOMILL_SOURCE_DIR) + "/tests/models/force_carriage.toml");
}

// The wall: Fx = -ke x on the tool (x > 0 presses into it), or a constant force; the accepted
// value is what the sensor reads.
class Wall : public InputProvider {
 public:
  Wall(const Model& model, double ke, double constant) : fx_(model.input_index("Fx")), ke_(ke), constant_(constant) {}
  void evaluate(double, const Eigen::VectorXd& q, const Eigen::VectorXd&, Eigen::VectorXd& u) override {
    u[fx_] = constant_ - ke_ * q[0];
  }
  bool input_jacobians(double, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::MatrixXd& du_dq,
                       Eigen::MatrixXd&) override {
    du_dq(fx_, 0) = -ke_;
    return true;
  }
  void accept(double, const Eigen::VectorXd& q, const Eigen::VectorXd&) override { force.x() = constant_ - ke_ * q[0]; }
  Eigen::Vector3d force = Eigen::Vector3d::Zero();

 private:
  int fx_;
  double ke_, constant_;
};

JointControllerSettings carriage_controller(const Model& model) {
  JointControllerSettings s;
  s.joints = {0};
  s.inputs = {model.input_index("U0")};
  s.gains = {PidGains{40.0, 20.0, 4.0, 10.0, 0}};
  s.numerical.frame = 0;
  s.numerical.task = {0};
  s.sample_rate = 100;
  s.start_time = 0.05;
  s.force_frame = 0;
  s.force_filter_hz = 15;
  return s;
}

GeneralizedAlphaSettings trapezoidal() {
  GeneralizedAlphaSettings gs;
  gs.step = 1e-4;  // 100 steps per sample
  gs.rho_infinity = 1.0;
  return gs;
}

// The controller with its sensor reading the wall, integrated from rest.
struct Rig {
  JointController controller;
  Wall wall;
  InputStack stack;
  GeneralizedAlpha integrator;
  Rig(const Model& model, const JointControllerSettings& s, double ke, double constant)
      : controller(model, s), wall(model, ke, constant), integrator(model, trapezoidal()) {
    wall.force.x() = constant - ke * model.initial_q[0];  // the force acts from t = 0
    controller.set_force_source(&wall.force, 0);
    stack.add(&wall);
    stack.add(controller.force_sensor());
    stack.add(&controller);
    integrator.initialize(0, model.initial_q, model.initial_qd, Eigen::VectorXd::Zero(model.nu), &stack);
  }
  void advance(double t) {
    while (integrator.time() < t - 1e-12) integrator.step(t);
  }
};

struct Run {
  std::vector<double> x, measured;  // at the samples
  bool failed = false;
  double failed_at = 0;
};

Run simulate(const Model& model, const JointControllerSettings& s, double ke, double t_end) {
  Rig rig(model, s, ke, 0);
  Run run;
  try {
    for (int k = 0; s.start_time + k / s.sample_rate < t_end; ++k) {
      rig.advance(s.start_time + k / s.sample_rate);
      run.x.push_back(rig.integrator.q()[0]);
      run.measured.push_back(rig.controller.force_loop_state().measured);
    }
  } catch (const IntegrationFailure& e) {
    run.failed = true;
    run.failed_at = e.time;
  }
  return run;
}

// The exact sampled-data solution, written from the laws in docs/case-file.md: the continuous
// plant z = [x, x', y1, y2, U, w] (the filter's two sections driven by F = -ke x, U held, w the
// integral of y2 since the last sample) advances over a sample by exp(A h) (Franklin, Powell &
// Workman, Digital Control, ch. 4); at each sample the reading F = w / h (the filtered force's
// mean over the sample period; 0 at the first, the plant at rest before it), the force loop
// (e = N - n F, I += ki h e, shift = kp e + I), then the PID (backward-Euler filtered derivative,
// no kick on the first sample) on the set point shift - x.
std::vector<double> exact_force_response(const JointControllerSettings& s, double ke, double t_end) {
  const ForceLoopSettings& f = *s.force_loop;
  const PidGains& g = s.gains[0];
  const double h = 1 / s.sample_rate, T = 1 / (2 * M_PI * s.force_filter_hz);
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  A(0, 1) = 1;
  A(1, 0) = -ke / m;
  A(1, 1) = -Kf * Kb / (Ra * m);
  A(1, 4) = Kf / (Ra * m);
  A(2, 0) = -ke / T;
  A(2, 2) = -1 / T;
  A(3, 2) = 1 / T;
  A(3, 3) = -1 / T;
  A(5, 3) = 1;
  const Eigen::Matrix<double, 6, 6> sample = (A * h).exp();
  Eigen::Matrix<double, 6, 1> z = Eigen::Matrix<double, 6, 1>::Zero();  // at rest on the wall until the first sample
  double integral = 0, pid_i = 0, pid_d = 0, previous = 0;
  const double tf = 1 / (2 * M_PI * g.derivative_cutoff);
  std::vector<double> measured;
  for (int k = 0; s.start_time + k * h < t_end; ++k) {
    const double force = f.direction.x() * z[5] / h;  // n . F, the filtered force's mean over the period
    z[5] = 0;
    measured.push_back(force);
    const double e = f.setpoint - force;
    integral += f.ki * h * e;
    const double shift = f.kp * e + integral;
    const double err = shift * f.direction.x() - z[0];
    if (k == 0) previous = err;
    pid_d = tf / (tf + h) * pid_d + g.kd / (tf + h) * (err - previous);
    previous = err;
    pid_i += g.ki * h * err;
    z[4] = g.kp * err + pid_i + pid_d;
    z = sample * z;
  }
  return measured;
}
}  // namespace

TEST_CASE("the discrete force loop on a linear 1-DOF plant follows its exact sampled-data step response",
          "[control][force]") {
  // Reference: the closed-form recurrence of exact_force_response (matrix exponential of the
  // plant, the filter and the held voltage; the loop's laws as documented), not the controller's
  // code. The simulation integrates the same plant with the trapezoidal rule (100 steps per
  // sample), the sensor with a first-order hold per step and its mean by the trapezoidal rule: all
  // second order in the step.
  const Model model = carriage();
  JointControllerSettings s = carriage_controller(model);
  ForceLoopSettings loop;
  loop.direction = Eigen::Vector3d::UnitX();  // f = Fx = -ke x: pressing along +x lowers f, so negative gains
  loop.setpoint = -2.0;                       // N
  loop.kp = -1e-3;                            // m/N
  loop.ki = -0.05;                            // m/(N s)
  loop.start_time = s.start_time;
  loop.max_shift = 0.1;  // m, well beyond the 10 mm the step asks
  s.force_loop = loop;
  const double ke = 200;  // N/m
  const Run run = simulate(model, s, ke, 8.0);
  const std::vector<double> exact = exact_force_response(s, ke, 8.0);
  REQUIRE_FALSE(run.failed);
  REQUIRE(run.measured.size() == exact.size());
  double gap = 0;
  for (size_t k = 0; k < exact.size(); ++k) gap = std::max(gap, std::abs(run.measured[k] - exact[k]));
  CHECK(gap < 1e-4 * std::abs(loop.setpoint));
  CHECK(exact.back() == Approx(loop.setpoint).epsilon(0.02));  // the step has settled
  CHECK(run.x.back() == Approx(-loop.setpoint / ke).epsilon(0.02));
}

TEST_CASE("force compensation cancels a constant tool force to the filter's decay", "[control][force]") {
  // Reference: statics and the filter's closed form. A constant force F0 on the tool from t = 0:
  // the filter's output for a step is F0 (1 - (1 + t/T) e^(-t/T)) (the critically damped second
  // order), the reading r_k at a sample its mean since the previous sample (since t = 0 at the
  // first), F0 (1 - (G(b) - G(a)) / (b - a)) with G(t) = -T (2 + t/T) e^(-t/T), carried forward
  // as r_k + (2T + h)/h (r_k - r_k-1) from the second sample on; the compensation asks
  // Kf U / Ra = -F0 times that of the motor, U = -Ra F0 (..)/Kf, at every sample whatever the
  // speed (the motor's law is affine in U).
  const Model model = carriage();
  JointControllerSettings s = carriage_controller(model);
  s.force_compensation = ForceCompensationSettings{s.force_filter_hz, 1.0};
  const double F0 = 3.0, T = 1 / (2 * M_PI * s.force_filter_hz);
  Rig rig(model, s, 0, F0);
  double worst = 0, last_residual = 0, previous = 0;
  const double h = 1 / s.sample_rate;
  for (int k = 0; k < 50; ++k) {
    const double tk = s.start_time + k * h;
    rig.advance(tk);
    // the residual force on the carriage over the next sample, F0 + Kf U / Ra, against its bound
    const double ta = k == 0 ? 0.0 : tk - h;
    auto G = [&](double t) { return -T * (2 + t / T) * std::exp(-t / T); };
    const double reading = F0 * (1 - (G(tk) - G(ta)) / (tk - ta));
    const double ahead = k == 0 ? reading : reading + (2 * T + h) / h * (reading - previous);
    previous = reading;
    const double bound = F0 - ahead;
    const double residual = F0 + Kf * rig.controller.force_compensation()[0] / Ra;
    worst = std::max(worst, std::abs(residual - bound));
    last_residual = residual;
  }
  // the first section's first-order hold is exact for a constant force; the second's input (the
  // first's output) is not linear over a step, nor is the second's output for the trapezoidal
  // mean: errors of order (dt/T)^2 / 12 = 7e-6 of F0
  CHECK(worst < 1e-5 * F0);
  CHECK(std::abs(last_residual) < 1e-8 * F0);  // 0.54 s on, (1 + t/T) e^(-t/T) = 3e-21
}

namespace {
// The sensor alone, fed a force by the step and read every `per_sample` steps.
struct SensorRun {
  std::vector<double> t, reading, ahead, filtered;  // at the samples
};
template <class Force>
SensorRun run_sensor(double filter_hz, double dt, int per_sample, int samples, Force force) {
  Eigen::Vector3d source(force(0.0), 0, 0);
  ForceSensor sensor(filter_hz, &source);
  sensor.start(0);
  const Eigen::VectorXd none;
  SensorRun run;
  for (int k = 1; k <= samples * per_sample; ++k) {
    const double t = k * dt;
    source.x() = force(t);
    sensor.accept(t, none, none);
    if (k % per_sample == 0) {
      sensor.sample();
      run.t.push_back(t);
      run.reading.push_back(sensor.reading().x());
      run.ahead.push_back(sensor.ahead().x());
      run.filtered.push_back(sensor.filtered().x());
    }
  }
  return run;
}
}  // namespace

TEST_CASE("the force sensor's readings keep a pulsed force's mean and carry a ramp over their delay", "[control][force]") {
  // Reference: the force's own mean and the filter's ramp response. (1) A force like the paper
  // cut's, one tooth at 8000 rpm (133.3 Hz) in up-milling: over the first quarter of each period
  // it rises as sin(2 pi phase) to its peak and drops to 0 as the tooth leaves; read at 100 Hz,
  // 3 samples in 4 periods, so the filter's output at the sample instants meets the tooth's
  // harmonics at three fixed phases and what the 40 Hz filter lets through of them stays as a
  // bias (0.9 % here); the mean over each sample period does not: the readings' mean over whole
  // 30 ms patterns is the mean of the force at the steps (the trapezoidal rule over a periodic
  // sequence, the filter's gain 1 at zero frequency). (2) A ramp F = c t: once
  // the filter's transient has gone the filter lags it by 2T, the period's mean by h/2 more, and
  // the reading carried forward is the force at the middle of the next sample period, c (t + h/2).
  const double dt = 2.5e-4, h = 0.01, peak = 1.0, period = 0.0075;
  auto lobe = [&](double t) {
    const double phase = std::fmod(t, period) / period;  // engaged over the first half
    return phase < 0.25 ? peak * std::sin(2 * M_PI * phase) : 0.0;
  };
  const SensorRun pulses = run_sensor(40, dt, 40, 300, lobe);
  double mean_reading = 0, mean_filtered = 0;
  int n = 0;
  for (size_t k = 60; k < pulses.t.size(); ++k) mean_reading += pulses.reading[k], mean_filtered += pulses.filtered[k], ++n;
  REQUIRE(n % 3 == 0);  // whole 30 ms patterns
  mean_reading /= n;
  mean_filtered /= n;
  double mean = 0;
  for (int k = 0; k < 120; ++k) mean += lobe(k * dt) / 120;  // one 30 ms pattern of steps
  INFO("force mean " << mean << " N, readings' mean " << mean_reading << " N, filter at the samples " << mean_filtered << " N");
  CHECK(std::abs(mean_reading - mean) < 1e-9 * mean);
  CHECK(std::abs(mean_filtered - mean) > 5e-3 * mean);  // what reading the filter at the instants would leave
  const double c = 0.5, T = 1 / (2 * M_PI * 40.0);      // N/s, s
  const SensorRun ramp = run_sensor(40, dt, 40, 100, [&](double t) { return c * t; });
  for (size_t k = 20; k < ramp.t.size(); ++k) {  // 0.2 s on: e^(-t/T) below 1e-20
    CHECK(ramp.reading[k] == Approx(c * (ramp.t[k] - h / 2 - 2 * T)).epsilon(1e-6));
    CHECK(ramp.ahead[k] == Approx(c * (ramp.t[k] + h / 2)).epsilon(1e-6));
  }
}

TEST_CASE("an unstable force gain stops the run with the time, the shift and the force", "[control][force]") {
  // Reference: the exact solution's multiplier. With the PID slow against the sample, the loop
  // is a discrete integrator whose gain ki h ke beyond 2 makes the force alternate and grow; the
  // run must stop on max_shift instead of diverging.
  const Model model = carriage();
  JointControllerSettings s = carriage_controller(model);
  ForceLoopSettings loop;
  loop.direction = Eigen::Vector3d::UnitX();
  loop.setpoint = -2.0;
  loop.ki = -5.0;  // ki h ke = 10
  loop.start_time = s.start_time;
  loop.max_shift = 0.05;
  s.force_loop = loop;
  const std::vector<double> exact = exact_force_response(s, 200, 1.0);
  CHECK(std::abs(exact.back()) > 1e3);  // the reference diverges too
  const Run run = simulate(model, s, 200, 5.0);
  CHECK(run.failed);
  CHECK(run.failed_at < 1.0);
}

TEST_CASE("force control case mistakes name the file and line; an unstable loop exits 3 with its rows",
          "[control][force][machining]") {
  // Reference: the rule for bad input (FILE:LINE, exit 2, nothing written) and the simulate
  // failure contract (exit 3, status incomplete, the rows kept).
  const fs::path dir = test::scratch_dir("force_errors");
  std::ifstream in(std::string(ROBOMILL_SOURCE_DIR) + "/cases/paper/milling_force_control_rigid.toml");
  std::stringstream raw;
  raw << in.rdbuf();
  const std::string text = raw.str();
  auto run = [&](const std::string& body) {
    std::ofstream(dir / "case.toml") << body;
    fs::remove_all(dir / "out");
    return test::run_command(std::string(ROBOMILL_CLI) + " simulate " + (dir / "case.toml").string() + " --out " +
                             (dir / "out").string() + " --quiet");
  };
  auto expect_error = [&](const std::string& from, const std::string& to, const std::string& message) {
    std::string body = text;
    const size_t at = body.find(from);
    REQUIRE(at != std::string::npos);
    const std::string line = std::to_string(std::count(body.begin(), body.begin() + at, '\n') + 1);
    body.replace(at, from.size(), to);
    const auto r = run(body);
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("case.toml:" + line + ": " + message) != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "out"));
  };
  expect_error("filter_hz = 40.0", "filter_hz = -40.0", "'filter_hz' must be positive");
  expect_error("gain = 1.0", "gain = nan", "'gain' must be a finite number");
  expect_error("direction = [0.0, 1.0]", "direction = [0.0, 0.0]", "force: 'direction' must be a finite, non-zero vector");
  expect_error("direction = [0.0, 1.0]", "direction = [0.0]", "force: 'direction' must be [dx, dy] or [dx, dy, dz]");
  expect_error("setpoint = -0.12", "setpoint = inf", "'setpoint' must be a finite number");
  expect_error("kp = 0.0, ki = 0.02", "kp = 0.0, ki = 0.0", "force: give 'kp' (m/N) or 'ki' (m/(N s)), not both zero");
  expect_error("max_shift = 0.004", "max_shift = 0.0", "'max_shift' must be positive");
  expect_error("max_shift = 0.004", "max_shift = 0.004, gain = 2", "unknown key 'gain' in [controller] force");
  expect_error("kp = 0.0, ki = 0.02", "kp = 0.0, ki = 0.02, filter_hz = 20.0",
               "force: 'filter_hz' differs from force_compensation's");
  // an unstable gain: shortened to 3 s, the loop from 2.1 s
  std::string body = text;
  body.replace(body.find("duration = 8.0"), 14, "duration = 3.0");
  body.replace(body.find("kp = 0.0, ki = 0.02"), 19, "kp = 0.0, ki = 200.0");
  const auto r = run(body);
  INFO(r.output);
  CHECK(r.exit_code == 3);
  const std::string summary = test::read_text(dir / "out" / "summary.json");
  CHECK(summary.find("\"status\": \"incomplete\"") != std::string::npos);
  CHECK(summary.find("force loop's set-point shift") != std::string::npos);
  const test::CsvTable c = test::read_csv(dir / "out" / "timeseries.csv");
  CHECK(c.rows.size() > 8000);  // the rows up to 2.1 s and beyond are kept
  fs::remove_all(dir);
}

TEST_CASE("force compensation keeps the paper robot within 10 um of its path without cutting",
          "[control][force][machining][paper]") {
  // Reference: the tracking run of the same controller without cutting (cases/paper/tracking_*):
  // with the cut's force cancelled the tool must follow the same path, over the whole 5.25 s runs
  // of the main job (the cut from 1.05 s; the tool's centre past the edge at 2.05 s, the whole
  // tool inside from 3.05 s). This needs the robot to feel the force the sensor measures: where
  // a controller sample restarts the integrator's accelerations from the force evaluated after
  // the step's material was erased (issue 20, item 3), the robot misses about half a step of the
  // cut's force at every sample inside a tooth's engagement (alpha_f = 0.44 of it, once in 4
  // revolutions: about 4 mN of the 112 mN mean), which the compensation adds and the slow servo
  // integrates into a drift (45 um at 5.25 s). The rows showed it: engaged controller-sample rows
  // with a zero force (below 1e-6 N, where other engaged rows carry 7e-5 N and more): none now.
  for (const std::string links : {"rigid", "flexible"}) {
    const fs::path dir = test::scratch_dir("force_paper_" + links);
    auto run = [&](const std::string& name) {
      const CaseSpec spec = read_case_file(std::string(ROBOMILL_SOURCE_DIR) + "/cases/paper/" + name);
      const machining::MachiningSpec ms = machining::read_machining(spec.file);
      const Model model = load_case_model(spec);
      machining::RobotMachining job(ms, spec, model);
      const fs::path out = dir / fs::path(name).stem();
      REQUIRE(run_simulation(spec, model, out.string(), job.inputs(), &job).status == "complete");
      return test::read_csv(out / "timeseries.csv");
    };
    const test::CsvTable cut = run("milling_compensated_" + links + ".toml");
    const test::CsvTable free = run("tracking_" + links + ".toml");
    REQUIRE(cut.number(cut.rows.size() - 1, "t") == Approx(5.25));
    REQUIRE(free.number(free.rows.size() - 1, "t") == Approx(5.25));
    double worst = 0, force = 0;
    size_t r = 0;
    for (size_t k = 0; k < free.rows.size(); ++k) {
      const double t = free.number(k, "t");
      while (r + 1 < cut.rows.size() && cut.number(r, "t") < t - 1e-9) ++r;
      REQUIRE(cut.number(r, "t") == Approx(t).margin(1e-9));
      worst = std::max(worst, std::hypot(cut.number(r, "tcp_x") - free.number(k, "tcp_x"),
                                         cut.number(r, "tcp_y") - free.number(k, "tcp_y")));
    }
    int engaged_samples = 0, zero_force = 0;  // controller samples at 0.05 s + k 0.01 s
    for (size_t k = 0; k < cut.rows.size(); ++k) {
      force = std::max(force, std::abs(cut.number(k, "Fy")));
      const double phase = (cut.number(k, "t") - 0.05) / 0.01;
      if (std::abs(phase - std::round(phase)) > 1e-6 || !(cut.number(k, "chip_thickness_max") > 0)) continue;
      ++engaged_samples;
      if (std::hypot(cut.number(k, "Fx"), cut.number(k, "Fy")) < 1e-6) ++zero_force;  // N; engaged steps: 7e-5 and up
    }
    INFO(links << ": " << worst * 1e6 << " um; " << zero_force << " of " << engaged_samples
               << " engaged controller-sample rows with a zero force");
    REQUIRE(engaged_samples > 50);
    CHECK(force > 0.3);    // N: it did cut
    CHECK(worst > 1e-9);   // and the cut does move it
    CHECK(zero_force == 0);  // every row carries the force of the step integrated
    CHECK(worst < 10e-6);    // m
    fs::remove_all(dir);
  }
}

TEST_CASE("the force loop holds the paper robot's y force at its set point", "[control][force][machining][paper]") {
  // Reference: the set point itself (the loop's integral action drives the mean error to zero),
  // and the same cut under position control (cases/paper/milling_compensated_*.toml), whose y
  // force is about -0.15 N: over the last second of cases/paper/milling_force_control_*.toml the
  // sensed y force averages within 1 % of the -0.12 N set point, rigid and flexible.
  for (const std::string links : {"rigid", "flexible"}) {
    const fs::path dir = test::scratch_dir("force_loop_paper_" + links);
    const std::string file = std::string(ROBOMILL_SOURCE_DIR) + "/cases/paper/milling_force_control_" + links + ".toml";
    const CaseSpec spec = read_case_file(file);
    const machining::MachiningSpec ms = machining::read_machining(spec.file);
    const Model model = load_case_model(spec);
    machining::RobotMachining job(ms, spec, model);
    const fs::path out = dir / "run";
    REQUIRE(run_simulation(spec, model, out.string(), job.inputs(), &job).status == "complete");
    const test::CsvTable rows = test::read_csv(out / "timeseries.csv");
    const double end = rows.number(rows.rows.size() - 1, "t");
    double sum = 0, error = 0;
    int count = 0;
    for (size_t k = 0; k < rows.rows.size(); ++k)
      if (rows.number(k, "t") >= end - 1) sum += rows.number(k, "force_measured"), error += rows.number(k, "force_error"), ++count;
    REQUIRE(count > 100);
    const double setpoint = -0.12, mean = sum / count;
    INFO(links << ": mean y force over the last second " << mean << " N, mean error " << error / count << " N");
    CHECK(std::abs(mean - setpoint) < 0.01 * std::abs(setpoint));
    CHECK(std::abs(error / count + (mean - setpoint)) < 1e-9);  // error = setpoint - force, as written
    fs::remove_all(dir);
  }
}
