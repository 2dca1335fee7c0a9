// Robot machining cases: the controlled robot (Appendix C gains, inverse kinematics) mills the
// Appendix D cut through its tool point; checked against geometry and statics.
#include "machining/robot_machining.hpp"

#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <map>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "core/error.hpp"
#include "milling/lobes.hpp"
#include "test_support.hpp"

using namespace robomill;
namespace fs = std::filesystem;

namespace {
fs::path scratch(const std::string& tag) { return robomill::test::scratch_dir("machining_" + tag); }
std::string paper_case(const std::string& name) {
  return std::string(ROBOMILL_SOURCE_DIR) + "/cases/paper/" + name;
}
}  // namespace

TEST_CASE("the rigid robot with the y spring cuts the stadium its tool point swept",
          "[machining]") {
  // Reference: geometry. The tool (R = 5 mm) enters the paper's workpiece (x >= 0, y <= 0) from
  // x = -10 mm along y = 0, so the material removed is the half-stadium R x_end + pi R^2 / 4 per
  // disc; feed marks (f^2 / 8R = 0.04 um) and chord sag are far below the tolerance. And statics:
  // the spring Kr = 9e8 N/m holds the tool point within a few Fy / Kr of its rest line: the tooth
  // frequency, 133 Hz, is far below that of the tool point on the spring (about 480 Hz), but the
  // first contact is a suddenly applied load, which deflects an oscillator by up to twice its
  // static deflection, and the x force and the robot's own forces add to it.
  const fs::path dir = scratch("spring");
  const CaseSpec spec = read_case_file(paper_case("milling_spring_rigid.toml"));
  const machining::MachiningSpec ms = machining::read_machining(spec.file);
  const Model model = load_case_model(spec);
  machining::RobotMachining job(ms, spec, model);
  const SimulationSummary s = run_simulation(spec, model, dir.string(), job.inputs(), &job);
  REQUIRE(s.status == "complete");
  job.write_outputs(dir.string());
  REQUIRE(fs::exists(dir / "surface.csv"));

  const test::CsvTable c = test::read_csv(dir / "timeseries.csv");
  double x_end = c.number(c.rows.size() - 1, "cut_x"), y_dev = 0, fy_max = 0;
  for (size_t r = 0; r < c.rows.size(); ++r) {
    y_dev = std::max(y_dev, std::abs(c.number(r, "cut_y")));
    fy_max = std::max(fy_max, std::abs(c.number(r, "Fy")));
  }
  const double R = 0.005;
  REQUIRE(x_end > 0.01);  // it has been cutting for a while
  const double removed = job.surface()->area(0);
  const double initial = 0.04 * 0.02;
  CHECK(initial - removed == Approx(R * x_end + M_PI * R * R / 4).epsilon(5e-3));
  CHECK(fy_max > 0.5);  // N: it did cut
  CHECK(y_dev < 3 * fy_max / 9e8);
  CHECK(y_dev > 0.5 * fy_max / 9e8);  // and the spring does carry the cutting force
  fs::remove_all(dir);
}

TEST_CASE("robot machining case mistakes name the file and line, and nothing is written",
          "[machining]") {
  // Reference: the brief's rule for bad input (FILE:LINE, exit code 2, no half-written output).
  const fs::path dir = scratch("errors");
  std::ifstream in(paper_case("milling_spring_rigid.toml"));
  std::stringstream raw;
  raw << in.rdbuf();
  std::stringstream text;  // the case with the default (numerical) inverse kinematics
  text << std::string(raw.str()).replace(raw.str().find("inverse_kinematics = \"planar3r\""), 31,
                                         "inverse_kinematics = \"numerical\"");
  // `located`: the message names the line of the mistake (a name checked against the model names
  // only the file)
  auto expect_error = [&](const std::string& from, const std::string& to, const std::string& message,
                          bool located = true) {
    std::string body = text.str();
    const size_t at = body.find(from);
    REQUIRE(at != std::string::npos);
    const std::string line = std::to_string(std::count(body.begin(), body.begin() + at, '\n') + 1 +
                                            (from[0] == '\n' ? 1 : 0));
    body.replace(at, from.size(), to);
    std::ofstream(dir / "case.toml") << body;
    fs::remove_all(dir / "out");
    const auto r = test::run_command(std::string(ROBOMILL_CLI) + " simulate " + (dir / "case.toml").string() +
                                     " --out " + (dir / "out").string());
    INFO(r.output);
    CHECK(r.exit_code == 2);
    const std::string where = located ? "case.toml:" + line + ": " + message : message;
    CHECK(r.output.find(where) != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "out"));
  };
  expect_error("ki = [0.79, 0.13, 1.29]", "ki = [0.79, 0.13]", "'ki' has 2 numbers but the controller has 3 joints");
  expect_error("kp = [19.62, 5.45, 2.18]", "kp = [19.62, 5.45, 2.18]\njoints = [\"q0\", \"q1\"]",
               "'kp' has 3 numbers but the controller has 2 joints");
  expect_error("sample_rate = 100.0", "actuators = [\"U0\", \"U1\"]\nsample_rate = 100.0",
               "[controller] has 3 joints but 2 actuators");
  expect_error("sample_rate = 100.0", "task = [\"x\", \"q\"]\nsample_rate = 100.0",
               "'q' is not a task row (x, y, z, rx, ry, rz)");
  expect_error("sample_rate = 100.0", "task = [\"x\", \"y\", \"z\", \"rz\"]\nsample_rate = 100.0",
               "the task has 4 rows but the controller only 3 joints");
  expect_error("inverse_kinematics = \"numerical\"", "inverse_kinematics = \"closed\"",
               "'inverse_kinematics' must be \"numerical\" or \"planar3r\"");
  expect_error("velocity = [0.005, 0.0]", "velocity = [0.005, 0.0, 0, 1]",
               "'velocity' must be [vx, vy] or [vx, vy, vz] (m/s, ground axes)");
  expect_error("sample_rate = 100.0", "tool_frame = \"flange\"\nsample_rate = 100.0",
               "[controller] model planar3r_rigid has no output frame 'flange'");
  expect_error("sample_rate = 100.0", "sample_rat = 100.0", "unknown key 'sample_rat' in [controller]");
  expect_error("\nstep = 2.5e-4", "\nstep = 5e-4",
               "[milling] at 8000 rpm the step must be at most 0.00025 s (30 steps per revolution", false);
  // names checked against the model, after reading, still point at their line
  expect_error("sample_rate = 100.0", "joints = [\"q0\", \"q1\", \"qx\"]\nsample_rate = 100.0",
               "[controller] model planar3r_rigid has no coordinate 'qx'");
  expect_error("Cr = 100.0", "Cx = 100.0", "model planar3r_rigid has no parameter 'Cx'");
  expect_error("rotation = \"ccw\"", "rotation = \"up\"", "'rotation' must be \"cw\" or \"ccw\"");
  expect_error("workpiece_origin = [1.21, -0.3]", "workpiece_origin = [1.21]", "'workpiece_origin' must be [x, y] (m)");
  fs::remove_all(dir);
}

TEST_CASE("absurd controller and spindle values are refused at their line, once the step is final", "[machining]") {
  // Reference: the bounds (1e6 Hz, 1e6 rpm, 1e9 steps or samples) and the step and sample counts
  // by hand; the seed's case is accepted.
  const std::string base = test::read_text(paper_case("milling_spring_rigid.toml"));
  const fs::path dir = scratch("bounds");
  auto refusal = [&](const std::vector<std::pair<std::string, std::string>>& edits) -> std::string {
    std::string body = base;
    for (const auto& [from, to] : edits) {
      const size_t at = body.find(from);
      REQUIRE(at != std::string::npos);
      body.replace(at, from.size(), to);
    }
    const fs::path file = dir / "case.toml";
    std::ofstream(file) << body;
    try {
      CaseSpec cs = read_case_file(file.string());
      machining::apply_to_case(machining::read_machining(file.string()), cs);
    } catch (const UserError& e) {
      CHECK(e.exit_code == 2);
      return test::named_as(e.what(), file.string(), "case.toml");
    }
    return "";
  };
  auto line_of = [&](const std::string& text) {
    return std::to_string(std::count(base.begin(), base.begin() + base.find(text), '\n') + 1);
  };
  const std::string rate = line_of("sample_rate = 100.0"), spindle = line_of("spindle_speed_rpm = 8000.0");
  CHECK(refusal({}).empty());
  CHECK(refusal({{"sample_rate = 100.0", "sample_rate = 1e300"}}) ==
        "case.toml:" + rate + ": 'sample_rate' is more than 1e6 Hz (a servo loop samples at 1-10 kHz)");
  CHECK(refusal({{"sample_rate = 100.0", "sample_rate = 1e6"}}).empty());  // 5.2e6 samples
  // (2000 - 0.05) s at 9e5 Hz: 1.8e9 samples, each one a step
  CHECK(refusal({{"duration = 5.25", "duration = 2000.0"}, {"sample_rate = 100.0", "sample_rate = 9e5"}})
            .find("case.toml:" + rate + ": 'sample_rate' = 900000 Hz over 'duration' makes 1.8e+09 controller samples") == 0);
  CHECK(refusal({{"spindle_speed_rpm = 8000.0", "spindle_speed_rpm = 1e300"}}) ==
        "case.toml:" + spindle + ": 'spindle_speed_rpm' is more than 1e6 rpm (the fastest spindles turn at a few 1e5 rpm)");
  // the step one revolution / steps_per_revolution = 7.5e-8 s over 1000 s: 1.33e10 steps, told at
  // the spindle speed that made the step
  CHECK(refusal({{"duration = 5.25", "duration = 1000.0"},
                 {"spindle_speed_rpm = 8000.0", "spindle_speed_rpm = 8000.0\nsteps_per_revolution = 100000"}})
            .find("case.toml:" + spindle + ": one revolution / 'steps_per_revolution' = 7.5e-08 s makes 'duration' / "
                  "step = 1.33e+10 integration steps") == 0);
  CHECK(refusal({{"sample_rate = 100.0", "sample_rate = 1e-300"}}).find("case.toml:" + rate + ": 'sample_rate' is less than 1 Hz") == 0);
  CHECK(refusal({{"sample_rate = 100.0", "sample_rate = 1.0"}}).empty());
  CHECK(refusal({{"spindle_speed_rpm = 8000.0", "spindle_speed_rpm = 1e-300"}}).find("case.toml:" + spindle + ": 'spindle_speed_rpm' is less than 1 rpm") == 0);
  // one sweep of the surface per 1e-300 rad would be 1e299 pieces a step (an int overflow before)
  CHECK(refusal({{"surface_angle_step = 0.0043633", "surface_angle_step = 1e-300"}})
            .find("case.toml:" + line_of("surface_angle_step = 0.0043633") + ": 'surface_angle_step' is less than 1e-6 rad") == 0);
  CHECK(refusal({{"kp = [19.62, 5.45, 2.18]", "kp = [1e300, 5.45, 2.18]"}}) ==
        "case.toml:" + line_of("kp = [19.62") + ": [controller] 'kp' of joint 0 is more than 1e15 in magnitude (the "
        "seed's gains are 0.1-40 V/rad)");
  fs::remove_all(dir);
}

TEST_CASE("a workpiece too large for its surface grid is refused at its line before anything is allocated",
          "[machining]") {
  // Reference: the grid's arithmetic: cells of a quarter tool radius (1.25 mm) over 1e6 m x 0.02 m
  // are 8e8 x 22 cells, far above 1e8; 1e300 m would overflow an int count of cells.
  const std::string base = test::read_text(paper_case("milling_spring_rigid.toml"));
  const fs::path dir = scratch("grid");
  const std::string line = std::to_string(std::count(base.begin(), base.begin() + base.find("workpiece = {"), '\n') + 1);
  for (const char* width : {"1e6", "1e300"}) {
    std::string body = base;
    body.replace(body.find("width = 0.04"), 12, std::string("width = ") + width);
    std::ofstream(dir / "case.toml") << body;
    const std::string file = (dir / "case.toml").string();
    const CaseSpec cs = read_case_file(file);
    const machining::MachiningSpec ms = machining::read_machining(file);
    const Model model = load_case_model(cs);
    try {
      machining::RobotMachining job(ms, cs, model);
      FAIL("accepted a workpiece " << width << " m wide");
    } catch (const UserError& e) {
      CHECK(test::named_as(e.what(), file, "case.toml").find("case.toml:" + line + ": [milling] the workpiece's surface grid "
                                                               "would be ") == 0);
      CHECK(std::string(e.what()).find("more than 1e8 cells") != std::string::npos);
    }
  }
  fs::remove_all(dir);
}

TEST_CASE("the chatter verdict of a machining run agrees with semi-discretization",
          "[machining][chatter]") {
  // Reference: a second method, our SDM (m = 100) for Insperger & Stepan's 1-DOF slot benchmark
  // at 10000 rpm (a lobe bottom). The run goes the robot's way: a generated model (the benchmark
  // mode on a feeding carriage, cases/validation/feed_carriage_tool.toml) whose tool point the
  // cutting process follows, sampled once per tooth period; 0.1 mm/tooth, so the time domain's
  // finite-feed shift (a few % at lobe bottoms, docs/milling.md) stays inside the 10 % margins.
  const std::string cache = test::scratch_dir("verdict_cache").string();
  ::setenv("ROBOMILL_CACHE", cache.c_str(), 1);
  milling::StabilityProblem p;
  p.teeth = 2, p.Kt = 6e8, p.Kn = 2e8;
  p.modes.x.push_back(milling::mode_from_mass(922, 0.011, 0.03993));
  milling::immersion_angles(0.01, 0.01, false, p.phi_start, p.phi_exit);
  milling::SdmSettings sdm;
  sdm.intervals = 100;
  milling::SdmWorkspace ws(p, sdm);
  ws.set_speed(10000 * M_PI / 30);
  const double critical = milling::sdm_critical_depth(ws, 2e-3, 1e-8);
  REQUIRE(critical == Approx(3.23e-4).epsilon(0.01));

  const fs::path dir = test::scratch_dir("verdict");
  char vary[128];
  std::snprintf(vary, sizeof vary, " --vary milling.axial_depth=%.6g:%.6g:2", 0.9 * critical, 1.1 * critical);
  const auto r = test::run_command(std::string(ROBOMILL_CLI) + " sweep " + std::string(ROBOMILL_SOURCE_DIR) +
                                   "/cases/validation/feed_carriage_slot.toml" + vary + " --out " + dir.string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const test::CsvTable c = test::read_csv(dir / "sweep.csv");
  REQUIRE(c.rows.size() == 2);
  CHECK(c.number(0, "chatter") == 0);
  CHECK(c.number(1, "chatter") == 1);
  // where |mu| crosses 1 between the two runs
  const double m0 = c.number(0, "chatter_multiplier"), m1 = c.number(1, "chatter_multiplier");
  REQUIRE(m0 < 1);
  REQUIRE(m1 > 1);
  const double boundary = critical * (0.9 + 0.2 * (1 - m0) / (m1 - m0));
  CHECK(boundary == Approx(critical).epsilon(0.05));
  fs::remove_all(dir);
  fs::remove_all(cache);
}

TEST_CASE("the paper's cases give their full-Newton solutions", "[machining][regression]") {
  // Reference: the summaries of cases/paper/*.toml solved with a fresh Jacobian at every Newton
  // iteration (integrator jacobian_refresh = 1, quadratic convergence to round-off; this tree, the
  // numerical inverse kinematics; the spring cases on the algebraic one). The default run keeps
  // its iteration matrix across steps and must land on the same solution: 1e-9 relative for the
  // removed volume and the peak force, the tool point's last row (10 digits in the CSV) to 1e-9 m.
  // Measured, default against full Newton: milling_rigid 4.7e-10 (volume), 2.7e-9 (chatter
  // metric); milling_flexible 8.8e-10, 1.4e-8; the flexible spring case 1.5e-12, 1.1e-8. The
  // matrix kept while it only divided the residual by 4 (before 2026-12-15) was 6e-8 and 1.6e-6
  // off on milling_flexible. The chatter multiplier, fitted to X_k - X_k-4 since 2026-12-22 (the
  // 100 Hz controller repeats every 4 tooth periods at 8000 rpm, milling/chatter.hpp): 1.3e-8
  // (milling_rigid), 4.7e-9 (milling_flexible) off full Newton's.
  // Not reproducible to that: with the 9e8 N/m spring the tool cuts sub-nanometre chips whose
  // clipping against the surface's chords decides the once-per-tooth samples, so round-off picks
  // one of several nearby outcomes. Measured: E changed by one ulp moves the flexible spring
  // case's chatter metric by 7 % and its volume by 1e-4; the rigid spring case's chatter metric
  // moved 5x and its volume 2e-4 when the eraser's arc points changed by 1e-17 m, its multiplier
  // differs from full Newton's by 6 %. Those are checked to what they can hold (the rigid spring
  // case's chatter statistics not at all: its verdict is).
  struct Expected {
    const char* name;
    std::vector<std::pair<const char*, double>> summary;
    double x_end, y_end;
    std::map<std::string, double> tolerance = {};  // relative, per key; 1e-9 where absent
    double position_margin = 1e-9;                 // m
  };
  const std::vector<Expected> expected = {
      {"tracking_rigid.toml", {{"controller_samples", 521}}, 1.225464484, -0.299826429},
      {"tracking_flexible.toml", {{"controller_samples", 521}}, 1.225464484, -0.2998264302},
      // Since 2026-12-22 the acceleration restart at each controller sample takes the cut's force at
      // the accepted state (before, the surface already erased: about 0 N, half a step of the cut's
      // impulse lost per sample): the volumes moved by +0.9 %, the chatter metrics fell 4.7x (no
      // more 100 Hz kick), the end points by 0.12 mm. Default against full Newton then: milling_rigid
      // 1.2e-9 (volume), 1.0e-7 (chatter metric), 1.8e-7 (multiplier); milling_flexible 6.3e-10,
      // 4.8e-9, 7.9e-8. The spring cases' verdicts give no multiplier now. The multiplier is fitted
      // to X_k - X_k-q since the verdict takes out the controller's forced period (q = 4 at 8000 rpm
      // and 100 Hz): default against full Newton 1.4e-6 (rigid) and 4.5e-7 (flexible).
      {"milling_rigid.toml",
       {{"chatter", 0}, {"removed_volume_m3", 7.407911093248971e-09}, {"peak_cutting_force_N", 1.165500831767726},
        {"chatter_metric", 0.00012070104817892622}, {"chatter_multiplier", 1.0224500924413025}},
       1.22490528, -0.3033949602, {{"removed_volume_m3", 3e-9}, {"chatter_metric", 1e-6}, {"chatter_multiplier", 5e-6}}},
      {"milling_flexible.toml",
       {{"chatter", 0}, {"removed_volume_m3", 7.407925941382062e-09}, {"peak_cutting_force_N", 1.165501766418779},
        {"chatter_metric", 0.00012078064289381477}, {"chatter_multiplier", 1.0200090680560887}},
       1.22490528, -0.3033949884, {{"chatter_metric", 5e-8}, {"chatter_multiplier", 5e-6}}},
      {"milling_spring_rigid.toml",
       {{"chatter", 0}, {"removed_volume_m3", 4.685100966641447e-09}, {"peak_cutting_force_N", 1.1883406383697999}},
       1.224816935, -0.3000000013, {{"removed_volume_m3", 1e-3}}, 2e-8},
      {"milling_spring_flexible.toml",
       {{"chatter", 0}, {"removed_volume_m3", 4.685101141829322e-09}, {"peak_cutting_force_N", 1.1883419915288864},
        {"chatter_metric", 6.3646956034694e-05}},
       1.224816933, -0.3000000008,
       {{"removed_volume_m3", 1e-3}, {"chatter_metric", 0.3}}, 2e-8},
  };
  for (const Expected& e : expected) {
    INFO(e.name);
    const fs::path dir = scratch("regression");
    const CaseSpec spec = read_case_file(paper_case(e.name));
    const machining::MachiningSpec ms = machining::read_machining(spec.file);
    const Model model = load_case_model(spec);
    machining::RobotMachining job(ms, spec, model);
    const SimulationSummary s = run_simulation(spec, model, dir.string(), job.inputs(), &job);
    REQUIRE(s.status == "complete");
    CHECK(s.steps == 21000);
    const auto values = job.summary_values();
    for (const auto& [key, value] : e.summary) {
      INFO(key);
      const std::string& name = key;  // clang 14 (the sanitizer build) cannot capture a structured binding
      auto it = std::find_if(values.begin(), values.end(), [&](const auto& kv) { return kv.first == name; });
      REQUIRE(it != values.end());
      const auto tol = e.tolerance.find(key);
      CHECK(it->second == Approx(value).epsilon(tol == e.tolerance.end() ? 1e-9 : tol->second));
    }
    const test::CsvTable c = test::read_csv(dir / "timeseries.csv");
    CHECK(c.number(c.rows.size() - 1, "tcp_x") == Approx(e.x_end).margin(e.position_margin));
    CHECK(c.number(c.rows.size() - 1, "tcp_y") == Approx(e.y_end).margin(e.position_margin));
    fs::remove_all(dir);
  }
}

TEST_CASE("the kept Newton matrix lands on the full-Newton solution of the paper's rigid cut",
          "[machining][integrator]") {
  // Reference: the same case with a fresh Jacobian at every iteration (a second solution of the
  // same equations, converged to round-off), run here rather than stored, on the rigid robot
  // whose Jacobians are cheap. Every row of the time series must agree to the CSV's last of 10
  // digits (1e-9 m, 1e-9 rad: one unit there, plus its decimal round-off), and the summary as in
  // the test above.
  auto run = [&](int refresh, const char* tag, std::vector<std::pair<std::string, double>>& summary) {
    const fs::path dir = scratch(tag);
    CaseSpec spec = read_case_file(paper_case("milling_rigid.toml"));
    spec.integrator.jacobian_refresh = refresh;
    const machining::MachiningSpec ms = machining::read_machining(spec.file);
    const Model model = load_case_model(spec);
    machining::RobotMachining job(ms, spec, model);
    const SimulationSummary s = run_simulation(spec, model, dir.string(), job.inputs(), &job);
    REQUIRE(s.status == "complete");
    summary = job.summary_values();
    test::CsvTable table = test::read_csv(dir / "timeseries.csv");
    fs::remove_all(dir);
    return table;
  };
  std::vector<std::pair<std::string, double>> kept, full;
  const test::CsvTable a = run(0, "kept_matrix", kept), b = run(1, "full_newton", full);
  REQUIRE(a.rows.size() == b.rows.size());
  double worst_position = 0, worst_angle = 0;
  for (size_t r = 0; r < a.rows.size(); ++r) {
    for (const char* col : {"tcp_x", "tcp_y"})
      worst_position = std::max(worst_position, std::abs(a.number(r, col) - b.number(r, col)));
    for (const char* col : {"q0", "q1", "q2"})
      worst_angle = std::max(worst_angle, std::abs(a.number(r, col) - b.number(r, col)));
  }
  CHECK(worst_position <= 1.5e-9);
  CHECK(worst_angle <= 1.5e-9);
  REQUIRE(kept.size() == full.size());
  // measured (the restart at samples with the accepted force, 2026-12-22): volume 1.2e-9, chatter
  // metric 1.0e-7 and multiplier 1.8e-7 (the metric is 4.7x smaller than with the erased-surface
  // restart, so the same absolute round-off is a larger share of it)
  for (size_t i = 0; i < kept.size(); ++i) {
    INFO(kept[i].first);
    if (kept[i].first == "chatter_metric")
      CHECK(kept[i].second == Approx(full[i].second).epsilon(1e-6));
    else if (kept[i].first == "chatter_multiplier")  // measured 1.4e-6 (fitted to X_k - X_k-4)
      CHECK(kept[i].second == Approx(full[i].second).epsilon(5e-6));
    else if (kept[i].first == "removed_volume_m3")
      CHECK(kept[i].second == Approx(full[i].second).epsilon(3e-9));
    else if (kept[i].first == "peak_cutting_force_N")
      CHECK(kept[i].second == Approx(full[i].second).epsilon(1e-9));
  }
}

namespace {
std::string robot6_case(const std::string& name) {
  return std::string(ROBOMILL_SOURCE_DIR) + "/cases/robot6/" + name;
}
std::string file_text(const std::string& path) { return test::read_text(path); }
}  // namespace

TEST_CASE("the 6-axis arm tracks a 5 mm/s line in space within a micrometre", "[machining][robot6]") {
  // Reference: the set point itself (a straight line at 5 mm/s along x, orientation held). After
  // the start from rest (0.14 mm of lag that the PI loops take back within 1 s) the tool point of
  // the rigid arm stays within 1 um of it in 3-D, cutting included, and the joint-compliant arm,
  // its motor angles fed back, within 3 um; the tool tip keeps the 0.05 mm depth within 2 um.
  for (const char* name : {"line_rigid.toml", "line_compliant.toml"}) {
    INFO(name);
    const bool compliant = std::string(name) == "line_compliant.toml";
    const fs::path dir = scratch("robot6_line");
    CaseSpec spec = read_case_file(robot6_case(name));
    const machining::MachiningSpec ms = machining::read_machining(spec.file);
    machining::apply_to_case(ms, spec);  // line_compliant.toml starts at its equilibrium
    const Model model = load_case_model(spec);
    machining::RobotMachining job(ms, spec, model);
    const SimulationSummary s = run_simulation(spec, model, dir.string(), job.inputs(), &job);
    REQUIRE(s.status == "complete");
    const test::CsvTable c = test::read_csv(dir / "timeseries.csv");
    const double settled = compliant ? 1.5 : 1.0;
    double worst = 0, depth_gap = 0, peak = 0;
    for (size_t r = 0; r < c.rows.size(); ++r) {
      if (c.number(r, "t") < settled) continue;
      Eigen::Vector3d e(c.number(r, "tcp_x") - c.number(r, "tcp_ref_x"), c.number(r, "tcp_y") - c.number(r, "tcp_ref_y"),
                        c.number(r, "tcp_z") - c.number(r, "tcp_ref_z"));
      worst = std::max(worst, e.norm());
      depth_gap = std::max(depth_gap, std::abs(c.number(r, "cut_z") + 5e-5));
      peak = std::max(peak, std::abs(c.number(r, "Fy")));
    }
    CHECK(worst < (compliant ? 3e-6 : 1e-6));
    CHECK(depth_gap < 2e-6);
    CHECK(peak > 0.3);  // N: it did cut
    // the set point moved 5 mm/s along x only
    const size_t last = c.rows.size() - 1;
    const double moving = c.number(last, "t") - (compliant ? 0.5 : 0.0);
    CHECK(c.number(last, "tcp_ref_x") - c.number(0, "tcp_ref_x") == Approx(0.005 * moving).epsilon(1e-9));
    CHECK(c.number(last, "tcp_ref_y") == Approx(c.number(0, "tcp_ref_y")).margin(1e-15));
    fs::remove_all(dir);
  }
}

TEST_CASE("6-axis machining mistakes are refused before the run, out-of-reach set points stop it",
          "[machining][robot6]") {
  // Reference: the brief's rules: bad input is FILE:LINE, exit code 2, nothing written; a run that
  // cannot go on says why, keeps its rows and exits with code 3.
  const fs::path dir = scratch("robot6_errors");
  const std::string body = file_text(robot6_case("line_rigid.toml"));
  auto run = [&](const std::string& text, const std::string& extra_file = "", const std::string& extra = "") {
    std::ofstream(dir / "case.toml") << text;
    if (!extra_file.empty()) std::ofstream(dir / extra_file) << extra;
    fs::remove_all(dir / "out");
    return test::run_command(std::string(ROBOMILL_CLI) + " simulate " + (dir / "case.toml").string() + " --out " +
                             (dir / "out").string());
  };
  auto edited = [&](const std::string& from, const std::string& to) {
    std::string b = body;
    const size_t at = b.find(from);
    REQUIRE(at != std::string::npos);
    return b.replace(at, from.size(), to);
  };
  auto line_of = [&](const std::string& what) {
    return std::to_string(std::count(body.begin(), body.begin() + body.find(what), '\n') + 1);
  };
  auto expect2 = [&](const test::CommandResult& r, const std::string& message) {
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(message) != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "out"));
  };
  expect2(run(edited("tool_axis = \"z\"", "tool_axis = \"x\"")),
          "case.toml:" + line_of("workpiece_pose") + ": [milling] the tool axis starts 90 deg from the workpiece normal");
  expect2(run(edited("origin = [1.209487536485,", "origin = [1.19,")),
          "case.toml:" + line_of("workpiece_pose") + ": [milling] the tool starts inside the material");
  expect2(run(edited("kd = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]", "kd = [0.0, 0.0, 0.0]")),
          "case.toml:" + line_of("kd = ") + ": 'kd' has 3 numbers but the controller has 6 joints");
  expect2(run(edited("velocity = [0.005, 0.0, 0.0]  # m/s, along x", "toolpath = \"bad.nc\""), "bad.nc",
              "G21\nG1 X1 F100\nG1 X2 W3\n"),
          "bad.nc:3: unknown word 'W'");
  // three of the six joints cannot hold a pose in space (the run the issue found silently wrong)
  {
    std::string three = body;
    auto swap = [&](const std::string& key, const std::string& line) {
      const size_t at = three.find(key);
      REQUIRE(at != std::string::npos);
      three.replace(at, three.find('\n', at) - at, line);
    };
    swap("joints = [", "joints = [\"q1\", \"q2\", \"q3\"]");
    swap("actuators = [", "actuators = [\"U1\", \"U2\", \"U3\"]");
    swap("kp = [", "kp = [3465.0, 3465.0, 2772.0]");
    swap("ki = [", "ki = [17325.0, 17325.0, 13860.0]");
    swap("kd = [", "kd = [0.0, 0.0, 0.0]");
    expect2(run(three), "case.toml:" + line_of("[controller]") +
                            ": [controller] the tool frame of model m20ia_rigid moves in space (6 task rows) but "
                            "the controller has only 3 joints: give 'task'");
  }
  expect2(run(edited("workpiece = { size = [0.04, 0.02, 0.01] }", "workpiece = { size = [0.04, -0.02, 0.01] }")),
          "case.toml:" + line_of("workpiece = ") + ": 'size' must be three positive lengths");

  // out of reach: the set point leaves at 0.4 m/s along x (no milling)
  std::string fast = edited("velocity = [0.005, 0.0, 0.0]", "velocity = [0.4, 0.0, 0.0]");
  fast = fast.substr(0, fast.find("[milling]")) + fast.substr(fast.find("[integrator]"));
  const auto r = run(fast);
  INFO(r.output);
  CHECK(r.exit_code == 3);
  const std::string summary = file_text((dir / "out" / "summary.json").string());
  CHECK(summary.find("\"status\": \"incomplete\"") != std::string::npos);
  CHECK(summary.find("the controller's set point is unreachable (residual") != std::string::npos);
  CHECK(summary.find("set point: x = ") != std::string::npos);
  const test::CsvTable c = test::read_csv(dir / "out" / "timeseries.csv");
  CHECK(c.rows.size() > 100);  // the rows up to the stop are kept
  // it stopped at the reach (data-sheet dimensions): with the tool vertical, the wrist centre is
  // 0.3 m above the tip, 0.448 m above joint 2, and the arm (0.79 m + hypot(0.25, 0.835) m) reaches
  // it at most sqrt(1.662^2 - 0.448^2) = 1.600 m ahead of joint 2 (x = 0.15 m): x = 1.750 m
  CHECK(c.number(c.rows.size() - 1, "tcp_ref_x") == Approx(1.750).margin(0.005));

  // plunging: a program that comes down on the box's top face from above
  const auto p = run(edited("velocity = [0.005, 0.0, 0.0]  # m/s, along x", "toolpath = \"plunge.nc\""), "plunge.nc",
                     "G0 X-10 Y0 Z2\nG0 X10 Y-10\nG1 Z-0.05 F60\n");
  INFO(p.output);
  CHECK(p.exit_code == 3);
  CHECK(file_text((dir / "out" / "summary.json").string()).find("the tool plunges") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("the 6-axis arm follows a G-code contour: set points on the programmed path", "[machining][robot6]") {
  // Reference: the program's geometry (cases/robot6/pocket_corner.nc, workpiece frame = the box's
  // pose, a translation): y = 0 up to x = 10 mm, the quarter circle of 5 mm about (10, -5) mm,
  // then x = 15 mm; every set point is on it, at the 0.05 mm depth, and the run ends at the last
  // point. The tool follows within the lag of its 30 rad/s loops at 10 mm/s (below 0.3 mm).
  const fs::path dir = scratch("robot6_contour");
  const CaseSpec spec = read_case_file(robot6_case("contour_rigid.toml"));
  const machining::MachiningSpec ms = machining::read_machining(spec.file);
  const Model model = load_case_model(spec);
  machining::RobotMachining job(ms, spec, model);
  const SimulationSummary s = run_simulation(spec, model, dir.string(), job.inputs(), &job);
  REQUIRE(s.status == "complete");
  const test::CsvTable c = test::read_csv(dir / "timeseries.csv");
  const Eigen::Vector3d origin = ms.milling->pose_origin;
  double off_path = 0, lag = 0;
  for (size_t r = 0; r < c.rows.size(); ++r) {
    const Eigen::Vector3d ref(c.number(r, "tcp_ref_x"), c.number(r, "tcp_ref_y"), c.number(r, "tcp_ref_z"));
    const Eigen::Vector3d w = 1e3 * (ref - origin);  // mm, workpiece frame
    double d;
    if (w.x() <= 10 && w.y() > -1e-5) d = std::abs(w.y());  // the CSV's 10 digits: 1e-6 mm
    else if (w.x() >= 15 - 1e-5 && w.y() <= -5) d = std::abs(w.x() - 15);
    else d = std::abs(std::hypot(w.x() - 10, w.y() + 5) - 5);
    off_path = std::max(off_path, std::max(d, std::abs(w.z() + 0.05)));
    const Eigen::Vector3d tool(c.number(r, "tcp_x"), c.number(r, "tcp_y"), c.number(r, "tcp_z"));
    lag = std::max(lag, (tool - ref).norm());
  }
  CHECK(off_path < 1e-5);  // mm, the CSV's resolution
  CHECK(lag < 3e-4);       // m
  // contour_error: the tool centre's distance from the same path (the line, the arc, the line at
  // Z-0.05), computed here from the cut_* columns (workpiece frame)
  double worst = 0, largest = 0;
  for (size_t r = 0; r < c.rows.size(); ++r) {
    const double x = 1e3 * c.number(r, "cut_x"), y = 1e3 * c.number(r, "cut_y"), z = 1e3 * c.number(r, "cut_z");
    const double line1 = x <= 10 ? std::abs(y) : std::hypot(x - 10, y);
    const double a = std::atan2(y + 5, x - 10);
    const double arc = a >= 0 && a <= M_PI / 2 ? std::abs(std::hypot(x - 10, y + 5) - 5)
                                               : std::min(std::hypot(x - 10, y), std::hypot(x - 15, y + 5));
    const double line2 = y <= -5 && y >= -10 ? std::abs(x - 15) : std::min(std::hypot(x - 15, y + 5), std::hypot(x - 15, y + 10));
    const double d = std::hypot(std::min({line1, arc, line2}), z + 0.05);  // mm
    worst = std::max(worst, std::abs(d - 1e3 * c.number(r, "contour_error")));
    largest = std::max(largest, d);
  }
  CHECK(worst < 1e-6);     // mm
  CHECK(largest > 1e-3);   // mm: the arm does leave the path (its lag in the corner's exact stop)
  const size_t last = c.rows.size() - 1;
  CHECK(1e3 * (c.number(last, "tcp_ref_x") - origin.x()) == Approx(15).margin(1e-5));
  CHECK(1e3 * (c.number(last, "tcp_ref_y") - origin.y()) == Approx(-10).margin(1e-5));
  const auto values = job.summary_values();
  CHECK(std::find_if(values.begin(), values.end(), [](const auto& kv) {
          return kv.first == "removed_volume_m3" && kv.second > 5e-9;
        }) != values.end());
  fs::remove_all(dir);
}

TEST_CASE("a G-code case runs its whole program: durations, feeds reached and runs that cut nothing",
          "[machining][robot6]") {
  // Reference: the program's closed-form times at a = 0.5 m/s^2. The tool starts at X-10 Y0
  // Z-0.05 of line_rigid.toml's box, 10 mm before its edge. Two G1 moves of 0.1 mm at F600
  // (10 mm/s needs v^2/a = 0.2 mm) are triangles: each peaks at sqrt(a L) = 7.07 mm/s and takes
  // 2 sqrt(L/a) = 28.28 ms, so the program ends at 56.57 ms (the motion starts at t = 0). An
  // omitted duration is that plus 0.2 s; a shorter one is refused at its line; the run cuts
  // nothing (10 mm from the box), which summary.json and stderr say, with the chatter keys null.
  const fs::path dir = scratch("robot6_gcode");
  std::string body = file_text(robot6_case("line_rigid.toml"));
  body.replace(body.find("velocity = [0.005, 0.0, 0.0]"), 28, "toolpath = \"short.nc\"");
  std::ofstream(dir / "short.nc") << "G21 G90\nG1 X-9.9 F600\nG1 X-9.8\n";
  auto run = [&](const std::string& text) {
    std::ofstream(dir / "case.toml") << text;
    fs::remove_all(dir / "out");
    return test::run_command(std::string(ROBOMILL_CLI) + " simulate " + (dir / "case.toml").string() + " --out " +
                             (dir / "out").string());
  };
  const double a = 0.5, L = 1e-4, end = 2 * 2 * std::sqrt(L / a);
  {
    std::string text = body;
    text.replace(text.find("duration = 5.25"), 15, "duration = 0.05");
    const auto r = run(text);
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("case.toml:7: 'duration' = 0.05 s ends before the toolpath: short.nc takes 0.0565685 s") !=
          std::string::npos);
    CHECK_FALSE(fs::exists(dir / "out"));
  }
  std::string text = body;
  text.erase(text.find("duration = 5.25"), text.find('\n', text.find("duration = 5.25")) - text.find("duration = 5.25"));
  const auto r = run(text);
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("short.nc:2: the G1 move of 0.1 mm never reaches its feed F600 (10 mm/s)") != std::string::npos);
  CHECK(r.output.find("warning: the run removed no material") != std::string::npos);
  const std::string summary = file_text((dir / "out" / "summary.json").string());
  const auto number = [&](const std::string& key) {
    const size_t at = summary.find("\"" + key + "\": ");
    REQUIRE(at != std::string::npos);
    return std::stod(summary.substr(at + key.size() + 4));
  };
  CHECK(number("duration") == Approx(end + 0.2).epsilon(1e-9));
  CHECK(number("program_time_s") == Approx(end).epsilon(1e-9));
  CHECK(number("feed_G1_commanded_m_s") == Approx(0.01).epsilon(1e-12));
  CHECK(number("feed_G1_reached_m_s") == Approx(std::sqrt(a * L)).epsilon(1e-6));
  CHECK(number("feed_G1_moves_below_feed") == 2);
  CHECK(number("removed_volume_m3") == 0);
  CHECK(summary.find("\"chatter\": null") != std::string::npos);
  CHECK(summary.find("\"chatter_reason\": \"no verdict") != std::string::npos);
  CHECK(summary.find("\"cut_warning\": \"the run removed no material") != std::string::npos);
  CHECK(summary.find("\"toolpath_warnings\": \"") != std::string::npos);
  // F900000 (15 m/s) at 8000 rpm with one tooth is 112 mm per tooth: not milling, refused at its line
  std::ofstream(dir / "short.nc") << "G21 G90\nG1 X-9.9 F900000\n";
  const auto fast = run(text);
  CHECK(fast.exit_code == 2);
  CHECK(fast.output.find("short.nc:2: F900000 mm/min is 1.125e+05 um per tooth at 8000 rpm with 1 teeth: more than "
                         "the tool's radius") != std::string::npos);
  // F6 (0.1 mm/s) is 0.75 um per tooth: told
  std::ofstream(dir / "short.nc") << "G21 G90\nG1 X-9.9 F6\n";
  const auto slow = run(text);
  CHECK(slow.exit_code == 0);
  CHECK(slow.output.find("short.nc:2: F6 mm/min is 0.75 um per tooth") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("a max_tilt_deg beyond what the 2.5-D surface represents is refused at its line", "[machining][robot6]") {
  // Reference: the bound of milling/process.hpp for line_rigid.toml's 10 mm tool 0.05 mm deep with
  // the default tolerance of a fifth of the depth (10 um): asin(10 um / 5 mm) = 0.1146 deg, below
  // which the tilt is allowed; 20 deg (the issue's) is refused, naming the bound and the 3-D stock.
  const fs::path dir = scratch("robot6_tilt");
  std::string body = file_text(robot6_case("line_rigid.toml"));
  const size_t at = body.find("tool_axis = \"z\"");
  const std::string line = std::to_string(std::count(body.begin(), body.begin() + at, '\n') + 1);
  for (const char* tilt : {"20", "0.12"}) {
    std::string text = body;
    text.replace(at, 15, std::string("max_tilt_deg = ") + tilt + "\ntool_axis = \"z\"");
    std::ofstream(dir / "case.toml") << text;
    const auto r = test::run_command(std::string(ROBOMILL_CLI) + " simulate " + (dir / "case.toml").string() +
                                     " --out " + (dir / "out").string());
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("case.toml:" + line + ": 'max_tilt_deg' = " + tilt + " is more than the 0.1146 deg the 2.5-D "
                        "surface represents") != std::string::npos);
    CHECK(r.output.find("a larger tilt needs a 3-D stock") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "out"));
  }
  // at run time: the joint-compliant arm starts vertical and tilts as its springs take the
  // cutting force (5.5e-6 deg at first contact, t = 1.515 s); with a limit of 1e-6 deg the cut stops
  // (exit 3, rows kept), saying so
  std::string compliant = file_text(robot6_case("line_compliant.toml"));
  compliant.replace(compliant.find("tool_axis = \"z\""), 15, "max_tilt_deg = 1e-6\ntool_axis = \"z\"");
  compliant.replace(compliant.find("duration = "), 11, "duration = 2.0 #");
  std::ofstream(dir / "case.toml") << compliant;
  const auto r = test::run_command(std::string(ROBOMILL_CLI) + " simulate " + (dir / "case.toml").string() + " --out " +
                                   (dir / "out").string());
  INFO(r.output);
  CHECK(r.exit_code == 3);
  CHECK(r.output.find("the tool cuts with its axis") != std::string::npos);
  CHECK(r.output.find("(limit 1e-06 deg): the 2.5-D cut does not apply (a tilted tool needs a 3-D stock") != std::string::npos);
  CHECK(test::read_csv(dir / "out" / "timeseries.csv").rows.size() > 100);
  fs::remove_all(dir);
}

TEST_CASE("a user's G-code pocket on the joint-compliant arm completes at the default layers",
          "[machining][robot6]") {
  // Reference: the depth logic's definition, on issue 20's job: a pocket (entry slot, R5 corners in
  // G3 I/J and R form, a G2 notch), 10 mm 3-flute 30 deg end mill, Al 7075 shear coefficients,
  // 6000 rpm, 15 mm/s, 1 mm deep, 40 steps per revolution, default settings (the edge
  // coefficients are left out here: their switch-on is another item of the issue). With layers
  // of the depth (a boundary at exactly 1 mm, as the old default) the tip's wander about it
  // stopped the run at t = 1.2 s as a plunge; now the default layers keep the boundary 0.2 mm below
  // and wander within depth_tolerance of a boundary is no plunge, so both complete, cut, and run
  // to the program's end plus 0.2 s.
  const fs::path dir = scratch("robot6_pocket");
  std::ofstream(dir / "pocket.nc") << "(A pocket: entry slot from beside the box, R5 corners in G3 I/J and R form, a G2 notch)\n"
    "(Workpiece frame: top face Z0, material X0..60 Y-40..0; the tool starts at X-10 Y-20 Z-1)\n"
    "G21 G90 G17\n"
    "S6000 M3\n"
    "G1 X30 Y-20 Z-1 F900   (entry slot, full immersion)\n"
    "G1 X30 Y-30\n"
    "G1 X40 Y-30\n"
    "G3 X45 Y-25 I0 J5      (R5 corner, I/J)\n"
    "G1 X45 Y-15\n"
    "G3 X40 Y-10 R5         (R5 corner, R)\n"
    "G1 X28 Y-10\n"
    "G2 X22 Y-10 I-3 J0     (a notch, clockwise)\n"
    "G1 X15 Y-10\n"
    "G0 Z2\n"
    "M5\n"
    "M30\n"
    "";
  const std::string body = "# The user's pocket on the 6-axis arm: 10 mm 3-flute 30 deg helix end mill, Al 7075 book\n"
    "# coefficients with edge coefficients, 6000 rpm, 15 mm/s, 1 mm deep, default settings.\n"
    "model = \"m20ia_joint_compliant\"\n"
    "output_step = 2.5e-4\n"
    "\n"
    "[controller]\n"
    "sample_rate = 100.0\n"
    "start_time = 0.0\n"
    "joints = [\"q1\", \"q2\", \"q3\", \"q4\", \"q5\", \"q6\"]\n"
    "feedback = [\"th1\", \"th2\", \"th3\", \"th4\", \"th5\", \"th6\"]\n"
    "actuators = [\"U1\", \"U2\", \"U3\", \"U4\", \"U5\", \"U6\"]\n"
    "kp = [3465.0, 3465.0, 2772.0, 720.0, 720.0, 450.0]\n"
    "ki = [17325.0, 17325.0, 13860.0, 3600.0, 3600.0, 2250.0]\n"
    "kd = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n"
    "gravity_compensation = true\n"
    "\n"
    "[trajectory]\n"
    "start_time = 0.5\n"
    "toolpath = \"pocket.nc\"\n"
    "\n"
    "[milling]\n"
    "axial_depth = 1e-3\n"
    "tool_axis = \"z\"\n"
    "steps_per_revolution = 40\n"
    "workpiece = { size = [0.06, 0.04, 0.01] }\n"
    "# the tool tip starts at (1.199487536485, 0, 0.673406127257) m = X-10 Y-20 Z-1 of the program\n"
    "workpiece_pose = { origin = [1.209487536485, 0.02, 0.674406127257], rpy = [0.0, 0.0, 0.0] }\n"
    "[milling.tool]\n"
    "diameter = 0.01\n"
    "teeth = 3\n"
    "helix_angle = 0.5235987755982988\n"
    "[milling.cutting]\n"
    "Ktc = 796e6\n"
    "Krc = 168.8e6\n"
    "Kac = 222e6\n"
    "Kte = 0.0\n"
    "Kre = 0.0\n"
    "Kae = 0.0\n"
    "\n"
    "[integrator]\n"
    "method = \"generalized-alpha\"\n"
    "rho_infinity = 0.8\n"
    "";
  for (const char* layers : {"", "max_depth = 2e-3\nmax_disc_thickness = 1e-3\n"}) {
    INFO(layers);
    std::string text = body;
    text.replace(text.find("axial_depth = 1e-3\n"), 19, std::string("axial_depth = 1e-3\n") + layers);
    std::ofstream(dir / "case.toml") << text;
    fs::remove_all(dir / "out");
    const auto r = test::run_command(std::string(ROBOMILL_CLI) + " simulate " + (dir / "case.toml").string() +
                                     " --out " + (dir / "out").string());
    INFO(r.output);
    CHECK(r.exit_code == 0);
    const std::string summary = file_text((dir / "out" / "summary.json").string());
    CHECK(summary.find("\"status\": \"complete\"") != std::string::npos);
    const test::CsvTable c = test::read_csv(dir / "out" / "timeseries.csv");
    double deepest = 0;
    for (size_t i = 0; i < c.rows.size(); ++i)  // while cutting (the arm settles beside the box first)
      if (c.number(i, "chip_thickness_max") > 0) deepest = std::max(deepest, -c.number(i, "cut_z"));
    CHECK(deepest > 1e-3);    // the tip went below the programmed depth (and the 1 mm boundary)
    CHECK(deepest < 1.2e-3);  // within the tolerance
    const size_t at = summary.find("\"removed_volume_m3\": ");
    REQUIRE(at != std::string::npos);
    CHECK(std::stod(summary.substr(at + 21)) > 5e-7);  // m^3: the slot alone is 1 mm x 10 mm x 30 mm
    const size_t d = summary.find("\"duration\": "), p = summary.find("\"program_time_s\": ");
    CHECK(std::stod(summary.substr(d + 12)) == Approx(0.5 + std::stod(summary.substr(p + 18)) + 0.2).epsilon(1e-12));
  }
  fs::remove_all(dir);
}
