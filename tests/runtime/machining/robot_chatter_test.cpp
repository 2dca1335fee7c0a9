// The robot run's chatter verdict (RobotMachining::summary_values, milling/chatter.hpp) against an
// independent reference: the lobe of the linearized closed loop (machining/robot_stability, the
// flip lobe of `robomill stability`), on the paper robot with the y spring, whole runs as the
// case sets them (5.25 s, 30 steps per revolution as the main job's chart).
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>

#include "machining/robot_machining.hpp"
#include "machining/robot_stability.hpp"
#include "milling/lobes.hpp"
#include "simulate/simulation.hpp"
#include "test_support.hpp"
#include "loaded_case.hpp"
#include "../milling/stability_benchmark.hpp"

using namespace robomill;
namespace fs = std::filesystem;

namespace {
using test::source;
using Loaded = test::LoadedCase;
Loaded load(const std::string& case_file) { return test::load_case(case_file); }

// The spring case at `rpm` and `depth` (m), 30 steps per revolution: its chatter summary keys.
std::map<std::string, double> run_spring_case(double rpm, double depth, const fs::path& dir) {
  std::string text = test::read_text(source("cases/paper/milling_spring_rigid.toml"));
  char speed[96], axial[64];
  std::snprintf(speed, sizeof speed, "spindle_speed_rpm = %.17g\nsteps_per_revolution = 30", rpm);
  std::snprintf(axial, sizeof axial, "axial_depth = %.17g ", depth);
  for (const auto& [pattern, with] : std::vector<std::pair<std::string, std::string>>{
           {"spindle_speed_rpm = 8000\\.0", speed}, {"axial_depth = 5e-5 ", axial}, {"output_step = 2\\.5e-4", "output_step = 1.0"}}) {
    const std::string before = text;
    text = std::regex_replace(text, std::regex(pattern), with);
    REQUIRE(text != before);
  }
  const fs::path run = dir / (std::to_string(int(rpm)) + "_" + std::to_string(depth));
  fs::create_directories(run);
  const fs::path file = run / "case.toml";
  std::ofstream(file) << text;
  const Loaded r = load(file.string());
  machining::RobotMachining job(r.machining, r.spec, r.model);
  const SimulationSummary s = run_simulation(r.spec, r.model, run.string(), job.inputs(), &job);
  REQUIRE(s.status == "complete");
  std::map<std::string, double> out;
  for (const auto& [key, value] : job.summary_values())
    if (key.rfind("chatter", 0) == 0) out[key] = value;
  REQUIRE(out.count("chatter"));
  return out;
}
}  // namespace

TEST_CASE("the robot's chatter verdict agrees with its linearized lobe well inside and outside it",
          "[machining][chatter]") {
  // Reference: the linearized closed loop's flip lobe (SDM, 40 intervals, the continuous
  // controller: robomill stability). At 0.5 x the lobe every run is stable, at 1.5 x every run
  // chatters; also the cells the verdict used to misjudge (chatter at 0.07-0.6 x the lobe:
  // forced motion of the 100 Hz controller beating with the tooth period, and the spring mode
  // rung by the surface's chord noise), which must be stable.
  const Loaded c = load(source("cases/paper/milling_spring_rigid.toml"));
  const auto poses = machining::stability_poses(c.machining, c.spec, c.model, 0, {});
  const fs::path dir = test::scratch_dir("robot_chatter_verdict");
  std::vector<std::pair<double, double>> stable_cells = {{7000, 2e-4}, {7000, 4e-4}, {9000, 2e-3},
                                                         {9000, 2.4e-3}, {6000, 1.1e-3}, {6000, 1.3e-3}};
  for (double rpm : {6000.0, 7000.0, 8000.0, 9000.0}) {
    milling::SdmWorkspace ws(poses[0].problem, {40});
    ws.set_speed(test::rpm(rpm));
    bool flip = false;
    const double critical = milling::critical_depth(ws, 8e-3, 1e-7, &flip);
    REQUIRE(critical < 6e-3);
    for (double factor : {0.5, 1.5}) {
      const auto v = run_spring_case(rpm, factor * critical, dir);
      INFO(rpm << " rpm at " << factor << " x the lobe " << critical << " m: metric " << v.at("chatter_metric")
               << ", multiplier " << v.at("chatter_multiplier") << ", confidence " << v.at("chatter_confidence"));
      CHECK(v.at("chatter") == (factor > 1 ? 1.0 : 0.0));
      CHECK(v.at("chatter_confidence") > 0.75);
    }
    for (const auto& [cell_rpm, depth] : stable_cells)
      if (cell_rpm == rpm) {
        const auto v = run_spring_case(rpm, depth, dir);
        INFO(rpm << " rpm, " << depth << " m (" << depth / critical << " x the lobe): metric " << v.at("chatter_metric")
                 << ", multiplier " << v.at("chatter_multiplier") << ", confidence " << v.at("chatter_confidence"));
        CHECK(v.at("chatter") == 0.0);
        // the controller's period: 100 Hz against the tooth period (q tooth periods = p samples)
        const double q = v.at("chatter_forced_period");
        CHECK(q == (rpm == 6000 ? 1 : rpm == 7000 ? 7 : 3));
      }
  }
  fs::remove_all(dir);
}

namespace {
// A robomill sweep of the spring case over `speeds` and `depths` (sweep axes) against the
// linearized lobe at each speed: the verdict of every cell outside 10 % of the lobe is checked.
void check_grid_against_lobe(const std::string& speeds, const std::string& depths, size_t cells, const char* label) {
  const Loaded c = load(source("cases/paper/milling_spring_rigid.toml"));
  const auto poses = machining::stability_poses(c.machining, c.spec, c.model, 0, {});
  const fs::path dir = test::scratch_dir("robot_chatter_chart");
  const auto r = test::run_command(std::string(ROBOMILL_CLI) + " sweep " + source("cases/paper/milling_spring_rigid.toml") +
                                   " --summary-only --quiet --fresh --threads 2 --out " + dir.string() +
                                   " --vary milling.steps_per_revolution=30:30:1 --vary milling.spindle_speed_rpm=" + speeds +
                                   " --vary milling.axial_depth=" + depths);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const test::CsvTable t = test::read_csv(dir / "sweep.csv");
  REQUIRE(t.rows.size() == cells);
  std::map<double, double> lobe;
  int outside = 0, disagree = 0, unsure = 0;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const double rpm = t.number(i, "milling.spindle_speed_rpm"), depth = t.number(i, "milling.axial_depth");
    if (!lobe.count(rpm)) {
      milling::SdmWorkspace ws(poses[0].problem, {40});
      ws.set_speed(test::rpm(rpm));
      lobe[rpm] = milling::critical_depth(ws, 8e-3, 1e-7);
    }
    const double ratio = depth / lobe[rpm];
    if (t.number(i, "chatter_confidence") < 0.9) ++unsure;
    if (ratio > 0.9 && ratio < 1.1) continue;
    ++outside;
    const double expected = ratio > 1 ? 1.0 : 0.0;
    INFO(rpm << " rpm, " << depth << " m: " << ratio << " x the lobe, chatter " << t.number(i, "chatter") << ", confidence "
             << t.number(i, "chatter_confidence"));
    CHECK(t.number(i, "chatter") == expected);
    if (t.number(i, "chatter") != expected) ++disagree;
  }
  std::printf("%s: %zu cells, %d outside +-10 %% of the lobe, %d of them disagree; %d with confidence < 0.9\n", label,
              t.rows.size(), outside, disagree, unsure);
  CHECK(outside >= int(0.9 * cells));
  fs::remove_all(dir);
}
}  // namespace

TEST_CASE("the main job's chatter chart: no cell outside 10 % of the linearized lobe contradicts it",
          "[machining][chatter][chart]") {
  // Reference: the linearized closed loop's lobe (SDM, 40 intervals, as robomill stability) at
  // each speed. The chart's grid is tools/main-job.sh's: robomill sweep over 13 speeds from 4000
  // to 16000 rpm and 15 depths from 0.2 to 3 mm, 30 steps per revolution, whole runs; then the
  // paper's range, 6000-9000 rpm and 0.2-4 mm. Cells within 10 % of the lobe are not judged.
  check_grid_against_lobe("4000:16000:13", "2e-4:3e-3:15", 195, "chatter chart");
  check_grid_against_lobe("6000:9000:4", "2e-4:4e-3:20", 80, "paper range");
}
