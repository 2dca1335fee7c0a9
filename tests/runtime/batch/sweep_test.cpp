// `robomill sweep`: a case over a grid of its keys, in parallel.
#include "batch/sweep.hpp"

#include <catch2/catch.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/stop.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using robomill::test::run_command;

namespace {
std::string cli() { return ROBOMILL_CLI; }
std::string paper(const std::string& f) { return std::string(ROBOMILL_SOURCE_DIR) + "/cases/paper/" + f; }
}  // namespace

TEST_CASE("a sweep over axial depth and spring stiffness: every run cuts what its tool swept",
          "[batch]") {
  // Reference: geometry, per run. The tool (R = 5 mm) entered the workpiece at x = -R along
  // y = 0 and ended at its last cut_x, so each run removed depth * (R x_end + pi R^2 / 4); deeper
  // cuts push the soft position control back, so x_end differs from run to run. And a second
  // path: the sweep on one thread and on two gives the same numbers, and any run repeated alone
  // with `robomill simulate` gives its row again.
  const fs::path dir = robomill::test::scratch_dir("sweep");
  const std::string vary = " --vary milling.axial_depth=2.5e-5:1e-4:3 --vary parameters.Kr=9e7:9e8:2 --summary-only";
  auto r2 = run_command(cli() + " sweep " + paper("milling_spring_rigid.toml") + vary + " --threads 2 --out " +
                        (dir / "two").string());
  INFO(r2.output);
  REQUIRE(r2.exit_code == 0);
  auto r1 = run_command(cli() + " sweep " + paper("milling_spring_rigid.toml") + vary + " --threads 1 --out " +
                        (dir / "one").string());
  REQUIRE(r1.exit_code == 0);
  const auto two = robomill::test::read_csv(dir / "two" / "sweep.csv");
  const auto one = robomill::test::read_csv(dir / "one" / "sweep.csv");
  REQUIRE(two.rows.size() == 6);
  REQUIRE(one.rows.size() == 6);
  const double R = 0.005;
  for (size_t i = 0; i < two.rows.size(); ++i) {
    CHECK(two.text(i, "status") == "complete");
    CHECK(two.text(i, "removed_volume_m3") == one.text(i, "removed_volume_m3"));
    CHECK(two.text(i, "peak_cutting_force_N") == one.text(i, "peak_cutting_force_N"));
    // the last row of the run's timeseries holds the tool centre in workpiece coordinates
    const auto ts = robomill::test::read_csv(dir / "two" / "runs" / ("000" + std::to_string(i)) / "timeseries.csv");
    const double x_end = ts.number(ts.rows.size() - 1, "cut_x");
    const double depth = two.number(i, "milling.axial_depth");
    CHECK(two.number(i, "removed_volume_m3") == Approx(depth * (R * x_end + M_PI * R * R / 4)).epsilon(5e-3));
  }
  CHECK(two.number(0, "milling.axial_depth") == Approx(2.5e-5));
  CHECK(two.number(1, "parameters.Kr") == Approx(9e8));
  // run 3 alone
  const fs::path run3 = dir / "two" / "runs" / "0003";
  auto alone = run_command(cli() + " simulate " + (run3 / "case.toml").string() + " --out " + (dir / "alone").string());
  REQUIRE(alone.exit_code == 0);
  std::ifstream a(dir / "alone" / "summary.json"), b(run3 / "summary.json");
  std::stringstream sa, sb;
  sa << a.rdbuf(), sb << b.rdbuf();
  auto volume = [](const std::string& json) {
    const size_t at = json.find("\"removed_volume_m3\": ");
    return json.substr(at, json.find('\n', at) - at);
  };
  CHECK(volume(sa.str()) == volume(sb.str()));
  fs::remove_all(dir);
}

TEST_CASE("a sweep with a bad key or a bad grid point writes nothing", "[batch]") {
  // Reference: the brief's rule for bad input (a clear error, exit code 2, nothing half-written).
  const fs::path dir = robomill::test::scratch_dir("sweep_bad");
  auto expect = [&](const std::string& vary, const std::string& message) {
    auto r = run_command(cli() + " sweep " + paper("milling_spring_rigid.toml") + " --vary " + vary + " --out " +
                         (dir / "out").string());
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(message) != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "out"));
  };
  expect("milling.tool=1:2:2", "milling_spring_rigid.toml:38: --vary milling.tool: 'tool' is not a number in the case");
  expect("milling.axial_depth=-1e-5:1e-5:2", "'axial_depth' must be positive");
  expect("milling.axial_depth=1e-5:2", "--vary must be KEY=FIRST:LAST:COUNT");
  expect("milling.axial_depth=1e-5,x", "'x' is not a number");
  expect("milling.axial_depth=1e-5 --vary milling.axial_depth=2e-5", "--vary milling.axial_depth is given twice");
  expect("milling.spindle_speed_rpm=8000:16000:2", "30 steps per revolution");
  fs::remove_all(dir);
}

TEST_CASE("with steps_per_revolution the step follows the spindle speed", "[batch]") {
  // Reference: the seed's rule of 30 steps per revolution (Section II.C): at 16000 rpm a
  // revolution is 3.75 ms, so the step is 0.125 ms and 5.25 s take 42000 steps.
  const fs::path dir = robomill::test::scratch_dir("sweep_spr");
  std::ifstream in(paper("milling_spring_rigid.toml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string body = text.str();
  body.replace(body.find("spindle_speed_rpm = 8000.0"), 26, "spindle_speed_rpm = 8000.0\nsteps_per_revolution = 30");
  std::ofstream(dir / "case.toml") << body;
  auto r = run_command(cli() + " sweep " + (dir / "case.toml").string() +
                       " --vary milling.spindle_speed_rpm=8000:16000:2 --summary-only --out " + (dir / "out").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  std::ifstream s(dir / "out" / "runs" / "0001" / "summary.json");
  std::stringstream js;
  js << s.rdbuf();
  CHECK(js.str().find("\"steps\": 42000") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("sweep axes: linear, geometric and listed values", "[batch]") {
  // Reference: the definitions (FIRST + (LAST - FIRST) i / (N - 1); FIRST (LAST / FIRST)^(i / (N - 1))).
  using robomill::batch::parse_axis;
  const auto lin = parse_axis("parameters.Kr=1:2:5");
  CHECK(lin.key == "parameters.Kr");
  REQUIRE(lin.values.size() == 5);
  CHECK(lin.values[1] == Approx(1.25));
  CHECK(lin.values[4] == 2.0);
  const auto geo = parse_axis("milling.axial_depth=1e-5:1e-3:3:log");
  REQUIRE(geo.values.size() == 3);
  CHECK(geo.values[0] == 1e-5);
  CHECK(geo.values[1] == Approx(1e-4).epsilon(1e-14));
  CHECK(geo.values[2] == 1e-3);
  const auto list = parse_axis("duration=0.5,2,1e1");
  CHECK(list.values == std::vector<double>{0.5, 2.0, 10.0});
  CHECK(parse_axis("duration=3").values == std::vector<double>{3.0});
  CHECK_THROWS_WITH(parse_axis("duration=-1:1:3:log"), Catch::Contains("FIRST > 0 and LAST > 0"));
  CHECK_THROWS_WITH(parse_axis("duration=1:2:3:lin"), Catch::Contains("can only be 'log'"));
  CHECK_THROWS_WITH(parse_axis("duration=1:2:2.5"), Catch::Contains("KEY=FIRST:LAST:COUNT"));
  int index = -1, count = -1;
  robomill::batch::parse_shard("2/8", index, count);
  CHECK(index == 2);
  CHECK(count == 8);
  CHECK_THROWS_WITH(robomill::batch::parse_shard("8/8", index, count), Catch::Contains("0 <= I < N"));
}

TEST_CASE("a failing run and a timed-out run are isolated and reported", "[batch]") {
  // Reference: a second path. Over a 2 x 2 grid of (Newton iterations, duration), one Newton
  // iteration per step cannot meet the tolerance (the integrator fails: "incomplete"), 2000 s of
  // pendulum do not fit in a 0.3 s limit ("timeout"); the one good run's row is that of the same
  // point swept alone, and the sweep says so with exit code 3.
  const fs::path dir = robomill::test::scratch_dir("sweep_isolated");
  const std::string pendulum = std::string(ROBOMILL_SOURCE_DIR) + "/tests/batch/pendulum_sweep.toml";
  auto r = run_command(cli() + " sweep " + pendulum +
                       " --vary integrator.max_iterations=30,1 --vary duration=1,2000 --run-timeout 0.3 --quiet "
                       "--threads 2 --out " + (dir / "grid").string());
  INFO(r.output);
  CHECK(r.exit_code == 3);
  CHECK(r.output.find("some runs did not complete") != std::string::npos);
  const auto grid = robomill::test::read_csv(dir / "grid" / "sweep.csv");
  REQUIRE(grid.rows.size() == 4);
  CHECK(grid.text(0, "status") == "complete");
  CHECK(grid.text(1, "status") == "timeout");
  CHECK(grid.text(2, "status") == "incomplete");
  CHECK(grid.text(3, "status") == "incomplete");
  CHECK(grid.number(1, "end_time_s") < 2000);
  CHECK(grid.number(1, "wall_time_s") == Approx(0.3).margin(0.25));
  auto alone = run_command(cli() + " sweep " + pendulum +
                           " --vary integrator.max_iterations=30 --vary duration=1 --quiet --out " +
                           (dir / "alone").string());
  REQUIRE(alone.exit_code == 0);
  const auto one = robomill::test::read_csv(dir / "alone" / "sweep.csv");
  CHECK(one.text(0, "end_time_s") == grid.text(0, "end_time_s"));
  CHECK(one.text(0, "steps") == grid.text(0, "steps"));
  CHECK(one.text(0, "newton_iterations") == grid.text(0, "newton_iterations"));
  // a resume keeps the three finished runs and the timeout (its limit is the same), redoes nothing
  auto again = run_command(cli() + " sweep " + pendulum +
                           " --vary integrator.max_iterations=30,1 --vary duration=1,2000 --run-timeout 0.3 --quiet "
                           "--out " + (dir / "grid").string());
  CHECK(again.output.find("4 kept from before, 0 run now") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("a stop request ends the run in flight as interrupted, with its rows, and a resume redoes it", "[batch]") {
  // Reference: a second path. The run stopped in flight keeps the first rows of the same run done
  // whole by the resume, byte for byte; the runs never started are "not run"; the resume redoes
  // exactly the interrupted and never-started runs.
  namespace batch = robomill::batch;
  const fs::path dir = robomill::test::scratch_dir("sweep_stop");
  const std::string pendulum = std::string(ROBOMILL_SOURCE_DIR) + "/tests/batch/pendulum_sweep.toml";
  const std::vector<batch::Axis> axes = {batch::parse_axis("parameters.L=1:2:4")};
  batch::SweepSettings s;
  s.threads = 1;
  s.quiet = true;
  // (rows stream into timeseries.csv.partial in the run's directory, itself partial while it runs)
  const fs::path out = dir / "out", partial_rows = out / "runs" / ".0000.partial" / "timeseries.csv.partial";
  std::thread watcher([&] {  // the signal handler's part: a stop once run 0 has written rows
    std::error_code ec;
    for (int i = 0; i < 20000; ++i) {
      const auto size = fs::file_size(partial_rows, ec);
      if (!ec && size > 1000) break;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    robomill::request_stop();
  });
  const batch::SweepResult stopped = batch::run_sweep(pendulum, axes, out.string(), s);
  watcher.join();
  robomill::clear_stop_request();
  CHECK(stopped.interrupted);
  CHECK(stopped.interrupted_runs == 1);
  CHECK(stopped.not_run == 3);
  CHECK(stopped.complete == 0);
  const auto table = robomill::test::read_csv(out / "sweep.csv");
  REQUIRE(table.rows.size() == 4);
  CHECK(table.text(0, "status") == "interrupted");
  CHECK(table.number(0, "end_time_s") < 20);
  for (size_t r = 1; r < 4; ++r) CHECK(table.text(r, "status") == "not run");
  const std::string sweep_summary = robomill::test::read_text(out / "summary.json");
  CHECK(sweep_summary.find("\"status\": \"interrupted\"") != std::string::npos);
  CHECK(sweep_summary.find("\"interrupted\": 1,") != std::string::npos);
  CHECK(robomill::test::read_text(out / "runs" / "0000" / "summary.json").find("\"status\": \"interrupted\"") !=
        std::string::npos);
  const std::string rows = robomill::test::read_text(out / "runs" / "0000" / "timeseries.csv");
  CHECK(std::count(rows.begin(), rows.end(), '\n') >= 2);

  const batch::SweepResult resumed = batch::run_sweep(pendulum, axes, out.string(), s);
  CHECK_FALSE(resumed.interrupted);
  CHECK(resumed.kept == 0);
  CHECK(resumed.ran == 4);
  CHECK(resumed.complete == 4);
  const std::string whole = robomill::test::read_text(out / "runs" / "0000" / "timeseries.csv");
  CHECK(whole.size() > rows.size());
  CHECK(whole.compare(0, rows.size(), rows) == 0);
  CHECK(robomill::test::read_text(out / "summary.json").find("\"status\": \"complete\"") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("a sweep of a G-code case finds the program named relative to the case", "[batch]") {
  // The runs' case files live in a staging directory: the toolpath must follow the case, as the
  // model file does. Reference: the one run of the case alone, whose removed volume the sweep's
  // run must equal (the same program, the same steps).
  const fs::path dir = robomill::test::scratch_dir("sweep_gcode");
  const std::string contour = std::string(ROBOMILL_SOURCE_DIR) + "/cases/robot6/contour_rigid.toml";
  auto alone = run_command(cli() + " simulate " + contour + " --quiet --out " + (dir / "alone").string());
  INFO(alone.output);
  REQUIRE(alone.exit_code == 0);
  auto r = run_command(cli() + " sweep " + contour + " --vary milling.axial_depth=5e-5 --quiet --out " +
                       (dir / "out").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  auto volume = [](const fs::path& summary) {
    const std::string text = robomill::test::read_text(summary.string());
    const size_t at = text.find("\"removed_volume_m3\": ");
    REQUIRE(at != std::string::npos);
    return std::stod(text.substr(at + 21));
  };
  CHECK(volume(dir / "out" / "runs" / "0000" / "summary.json") == volume(dir / "alone" / "summary.json"));
  fs::remove_all(dir);
}

TEST_CASE("a summary-only sweep of a G-code case without a duration runs to the program's end", "[batch]") {
  // The omitted duration is the program's time and 0.2 s (docs/case-file.md); the one output row of
  // --summary-only must be at that end, not at a default. Reference: the case run alone, whose end
  // time and removed volume the summary-only run must equal.
  const fs::path dir = robomill::test::scratch_dir("sweep_summary_only_gcode");
  const std::string pocket = std::string(ROBOMILL_SOURCE_DIR) + "/cases/robot6/pocket_al7075.toml";
  REQUIRE(robomill::test::read_text(pocket).find("\nduration") == std::string::npos);
  auto alone = run_command(cli() + " simulate " + pocket + " --quiet --out " + (dir / "alone").string());
  INFO(alone.output);
  REQUIRE(alone.exit_code == 0);
  auto r = run_command(cli() + " sweep " + pocket + " --vary milling.axial_depth=1e-3 --summary-only --quiet --out " +
                       (dir / "out").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  auto number = [](const fs::path& summary, const std::string& key) {
    const std::string text = robomill::test::read_text(summary.string());
    const size_t at = text.find("\"" + key + "\": ");
    REQUIRE(at != std::string::npos);
    return std::stod(text.substr(at + key.size() + 4));
  };
  const fs::path run = dir / "out" / "runs" / "0000" / "summary.json";
  CHECK(number(run, "end_time") == Approx(number(dir / "alone" / "summary.json", "end_time")).margin(1e-9));
  CHECK(number(run, "end_time") > 6.1);
  CHECK(number(run, "removed_volume_m3") == Approx(number(dir / "alone" / "summary.json", "removed_volume_m3")).epsilon(1e-12));
  fs::remove_all(dir);
}
