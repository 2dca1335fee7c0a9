// `robomill plot RUN_DIR` end to end on each kind of run: a plain simulation (pendulum), milling
// without a controller (the feed carriage slot), the paper's controlled planar robot milling, and
// the 6-axis arm milling in space. Reference: the PNG format (ISO/IEC 15948): the 8-byte signature,
// an IHDR chunk of 13 bytes first with a nonzero width and height, an IEND chunk last.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "test_support.hpp"

namespace fs = std::filesystem;
using robomill::test::run_command;

namespace {

const std::set<std::string> kAllPlots = {"timeseries.png",    "tool_point.png",    "tracking.png",
                                         "tool_error_3d.png", "cutting_force.png", "surface.png"};

std::uint32_t big_endian(const std::string& s, size_t at) {
  return (std::uint32_t(std::uint8_t(s[at])) << 24) | (std::uint32_t(std::uint8_t(s[at + 1])) << 16) |
         (std::uint32_t(std::uint8_t(s[at + 2])) << 8) | std::uint32_t(std::uint8_t(s[at + 3]));
}

// Whether the file is a whole PNG: signature, IHDR with a picture in it, chunks that add up to IEND.
bool is_png(const fs::path& path, std::string& why) {
  std::ifstream in(path, std::ios::binary);
  const std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (s.size() < 8 + 25 + 12 || s.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return why = "no PNG signature", false;
  if (big_endian(s, 8) != 13 || s.compare(12, 4, "IHDR") != 0) return why = "IHDR is not the first chunk", false;
  if (big_endian(s, 16) == 0 || big_endian(s, 20) == 0) return why = "zero width or height", false;
  size_t at = 8;
  std::string type;
  while (at + 12 <= s.size()) {  // length, type, data, CRC
    type = s.substr(at + 4, 4);
    at += 12 + big_endian(s, at);
    if (type == "IEND") break;
  }
  if (type != "IEND" || at != s.size()) return why = "chunks do not end with IEND at the end of the file", false;
  return true;
}

// A case from the project, with its duration cut short and its model path made absolute.
fs::path short_case(const fs::path& dir, const std::string& source, double duration, const std::string& model = "") {
  std::string text = robomill::test::read_text(fs::path(ROBOMILL_SOURCE_DIR) / source);
  REQUIRE(!text.empty());
  text = std::regex_replace(text, std::regex("\\nduration = [^\\n]*"), "\nduration = " + std::to_string(duration));
  if (!model.empty()) text = std::regex_replace(text, std::regex("\\nmodel = [^\\n]*"), "\nmodel = \"" + model + "\"");
  const fs::path path = dir / "case.toml";
  std::ofstream(path) << text;
  return path;
}

// The build's Python has matplotlib: without it every plot fails, and the test says why.
void require_matplotlib() {
  const auto r = run_command(std::string("'") + ROBOMILL_PYTHON + "' -c 'import matplotlib'");
  if (r.exit_code != 0)
    FAIL(std::string(ROBOMILL_PYTHON) + " cannot import matplotlib: install python3-matplotlib "
         "(tools/install-deps.sh) -- robomill plot needs it\n" + r.output);
}

// simulate the case, then plot it; exactly `expected` PNGs appear, each a whole PNG. With a
// comparison script (tools/plot_machining.py, plot_robot6.py: OUT.png DIR LABEL ...), it draws the run too.
void simulate_and_plot(const fs::path& dir, const fs::path& case_file, const std::set<std::string>& expected,
                       const std::string& comparison_script = "") {
  require_matplotlib();
  const fs::path run = dir / "run";
  const auto sim = run_command(std::string(ROBOMILL_CLI) + " simulate '" + case_file.string() + "' --out '" +
                               run.string() + "'");
  INFO(sim.output);
  REQUIRE(sim.exit_code == 0);
  for (const auto& png : kAllPlots) fs::remove(run / png);  // simulate draws surface.png itself
  const auto r = run_command(std::string(ROBOMILL_CLI) + " plot '" + run.string() + "'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  REQUIRE(r.output.find("Traceback") == std::string::npos);
  std::set<std::string> written;
  for (const auto& entry : fs::directory_iterator(run)) {
    const std::string name = entry.path().filename().string();
    REQUIRE(name.find(".tmp") == std::string::npos);  // written by rename, nothing left over
    if (entry.path().extension() == ".png") written.insert(name);
  }
  CHECK(written == expected);
  for (const auto& name : expected) {
    INFO(name);
    std::string why;
    CHECK(fs::file_size(run / name) > 1000);  // axes, labels and a line take tens of kB
    const bool png = is_png(run / name, why);
    INFO(why);
    CHECK(png);
  }
  if (comparison_script.empty()) return;
  const fs::path out = dir / "comparison.png";
  const auto c = run_command(std::string("'") + ROBOMILL_PYTHON + "' '" + ROBOMILL_SOURCE_DIR + "/tools/" +
                             comparison_script + "' '" + out.string() + "' '" + run.string() + "' run");
  INFO(c.output);
  REQUIRE(c.exit_code == 0);
  REQUIRE(c.output.find("Traceback") == std::string::npos);
  std::string why;
  const bool png = is_png(out, why);
  INFO(why);
  CHECK(png);
}

}  // namespace

TEST_CASE("robomill plot: a plain simulation gets its time series only", "[plot]") {
  const fs::path dir = robomill::test::scratch_dir("plot_pendulum");
  std::ofstream(dir / "case.toml") << "model = \"pendulum\"\nduration = 1.0\noutput_step = 0.01\n"
                                      "[initial]\ntheta = 0.5\n";
  simulate_and_plot(dir, dir / "case.toml", {"timeseries.png"});
  fs::remove_all(dir);
}

TEST_CASE("robomill plot: milling without a controller has no set point to track", "[plot]") {
  const fs::path dir = robomill::test::scratch_dir("plot_slot");
  const std::string model = (fs::path(ROBOMILL_SOURCE_DIR) / "cases/validation/feed_carriage_tool.toml").string();
  simulate_and_plot(dir, short_case(dir, "cases/validation/feed_carriage_slot.toml", 0.03, model),
                    {"timeseries.png", "tool_point.png", "cutting_force.png", "surface.png"}, "plot_machining.py");
  fs::remove_all(dir);
}

TEST_CASE("robomill plot: the paper's controlled planar robot milling", "[plot]") {
  const fs::path dir = robomill::test::scratch_dir("plot_paper");
  simulate_and_plot(dir, short_case(dir, "cases/paper/milling_rigid.toml", 0.1),
                    {"timeseries.png", "tool_point.png", "tracking.png", "cutting_force.png", "surface.png"},
                    "plot_machining.py");
  fs::remove_all(dir);
}

TEST_CASE("robomill plot: the 6-axis arm in space adds the 3-D tool error", "[plot]") {
  const fs::path dir = robomill::test::scratch_dir("plot_robot6");
  simulate_and_plot(dir, short_case(dir, "cases/robot6/line_rigid.toml", 0.05), kAllPlots, "plot_robot6.py");
  fs::remove_all(dir);
}

TEST_CASE("robomill plot: a directory without timeseries.csv, or with no rows in it, is refused", "[plot]") {
  const fs::path dir = robomill::test::scratch_dir("plot_empty");
  const auto r = run_command(std::string(ROBOMILL_CLI) + " plot '" + dir.string() + "'");
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("no timeseries.csv") != std::string::npos);
  CHECK(fs::is_empty(dir));
  std::ofstream(dir / "timeseries.csv") << "t,theta,theta_dot\n";  // a header and no rows
  const auto empty = run_command(std::string(ROBOMILL_CLI) + " plot '" + dir.string() + "'");
  INFO(empty.output);
  CHECK(empty.exit_code == 2);
  CHECK(empty.output.find("no rows to plot") != std::string::npos);
  CHECK(empty.output.find("Traceback") == std::string::npos);
  fs::remove_all(dir);
}

// --plots on the paper's whole rigid milling run (5.25 s simulated). Reference for the wall time:
// the run's own simulation time it prints; drawing surface.png takes about 0.8 s of CPU, so a
// command that waited for it could not stay within 0.5 s of its simulation.
TEST_CASE("simulate --plots: background returns at once and the PNG follows; none draws nothing", "[plot]") {
  const fs::path dir = robomill::test::scratch_dir("plot_modes");
  const std::string case_file = std::string(ROBOMILL_SOURCE_DIR) + "/cases/paper/milling_rigid.toml";
  auto simulate = [&](const std::string& name, const std::string& flags, double& wall, double& simulation) {
    const auto start = std::chrono::steady_clock::now();
    const auto r = run_command(std::string(ROBOMILL_CLI) + " simulate '" + case_file + "' --quiet --out '" +
                               (dir / name).string() + "' " + flags);
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    std::smatch m;
    REQUIRE(std::regex_search(r.output, m, std::regex(" in ([0-9.]+) s;")));
    simulation = std::stod(m[1]);
    return r.output;
  };
  double wall = 0, simulation = 0;
  const std::string background = simulate("background", "--plots background", wall, simulation);
  CHECK(background.find("surface.png: drawn in the background") != std::string::npos);
  CHECK(wall < simulation + 0.5);
  const fs::path png = dir / "background" / "surface.png";
  for (int i = 0; i < 600 && !fs::exists(png); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::string why;
  const bool whole = fs::exists(png) && is_png(png, why);
  INFO(why << "; " << robomill::test::read_text(dir / "background" / "plots.log"));
  CHECK(whole);

  // not a terminal (a script, this test): no plotter unless asked
  simulate("default", "", wall, simulation);
  CHECK(wall < simulation + 0.5);
  CHECK_FALSE(fs::exists(dir / "default" / "surface.png"));
  CHECK_FALSE(fs::exists(dir / "default" / "plots.log"));
  CHECK(fs::exists(dir / "default" / "surface.csv"));

  simulate("wait", "--plots wait", wall, simulation);
  CHECK(is_png(dir / "wait" / "surface.png", why));  // there when the command returns

  CHECK(run_command(std::string(ROBOMILL_CLI) + " simulate '" + case_file + "' --plots later --out '" +
                    (dir / "bad").string() + "'").exit_code == 2);
  CHECK_FALSE(fs::exists(dir / "bad"));
  fs::remove_all(dir);
}
