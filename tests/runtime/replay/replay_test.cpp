// robomill replay: the page's data from a run directory (the browser side: tests/replay/browser_test.sh).
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "replay/replay.hpp"
#include "runtime/linear/test_models.hpp"
#include "simulate/simulation.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {
// The JSON the page embeds.
nlohmann::json page_data(const std::string& page) {
  const std::string open = "id=\"replay-data\">";
  const size_t a = page.find(open);
  REQUIRE(a != std::string::npos);
  const size_t b = page.find("</script>", a);
  return nlohmann::json::parse(page.substr(a + open.size(), b - a - open.size()));
}

// A run of two frames (a base turning about z and an arm 0.5 m along its x) whose tool centre
// moves along x at 1 cm/s through a square workpiece [0, 0.02] x [-0.02, 0]; its final boundary
// holds a point at (0.01, 0) the tool (radius 5 mm) reaches when its centre is at x = 0.005.
fs::path write_run(const std::string& tag, int rows) {
  const fs::path dir = robomill::test::scratch_dir("replay_" + tag);
  std::ofstream(dir / "frames.json") << R"({"model": "toy", "frames": [
    {"name": "base", "parent": "ground", "rest_length": 0.0},
    {"name": "arm", "parent": "base", "rest_length": 0.5}], "outputs": ["arm"]})";
  std::ofstream frames(dir / "frames.csv"), series(dir / "timeseries.csv");
  frames << "t,base_x,base_y,base_z,base_rx,base_ry,base_rz,arm_x,arm_y,arm_z,arm_rx,arm_ry,arm_rz\n";
  series << "t,tcp_ref_x,tcp_ref_y,tcp_ref_z,cut_x,cut_y\n";
  for (int i = 0; i < rows; ++i) {
    const double t = 0.01 * i, a = 0.1 * t;
    frames << t << ",0,0,0,0,0," << a << "," << 0.5 * std::cos(a) << "," << 0.5 * std::sin(a) << ",0,0,0," << a << "\n";
    series << t << ",1,2,3," << -0.01 + 0.01 * t << ",-0.004\n";
  }
  std::ofstream(dir / "scene.json") << R"({"tool_frame": "arm", "tool_axis": [0, 0, 1], "tool_radius": 0.005,
    "depth_limit": 1e-4, "axial_depth": 1e-4, "discs": 1, "workpiece": "planar", "size": [0.02, 0.02, 0],
    "origin": [0, 0, 0], "rotation": [1, 0, 0, 0, 1, 0, 0, 0, 1]})";
  std::ofstream(dir / "surface.csv") << "disc,chain,x_m,y_m\n0,0,0,0\n0,0,0,-0.02\n0,0,0.02,-0.02\n0,0,0.02,0\n0,0,0.01,0\n";
  std::ofstream(dir / "summary.json") << R"({"case": "toy.toml", "status": "complete"})";
  return dir;
}
}  // namespace

TEST_CASE("replay: the page holds the run's frames, decimated, and when the tool reached the surface", "[replay]") {
  // Reference: the run is written by hand, so every number the page must hold is known: the
  // samples (every 4th row and the last), the set point, and the time the tool first came within
  // its radius of each surface point (the centre at (-0.01 + 0.01 t, -0.004)).
  const fs::path dir = write_run("page", 301);
  robomill::replay::ReplaySettings s;
  s.max_samples = 76;
  const std::string path = robomill::replay::write_replay(dir.string(), s);
  REQUIRE(path == (dir / "replay.html").string());
  const std::string page = robomill::test::read_text(path);
  CHECK(page.find("THREE.OrbitControls") != std::string::npos);  // inlined, not linked
  CHECK(page.find("src=\"http") == std::string::npos);
  const nlohmann::json d = page_data(page);
  CHECK(d["frames"].size() == 2);
  CHECK(d["frames"][1]["parent"] == 0);
  CHECK(d["frames"][1]["rest_length"] == 0.5);
  CHECK(d["tool"] == 1);
  CHECK(d["source_rows"] == 301);
  CHECK(d["stride"] == 4);
  REQUIRE(d["t"].size() == 76);  // rows 0, 4, ..., 300
  CHECK(d["t"][75].get<double>() == Approx(3.0));
  CHECK(d["pose"].size() == 76 * 2 * 6);
  CHECK(d["pose"][6 * 2 * 75 + 6].get<double>() == Approx(0.5 * std::cos(0.3)));
  CHECK(d["setpoint"].size() == 76 * 3);
  CHECK(d["setpoint"][2] == 3);
  // surface: the centre comes within 5.005 mm + 0.1 um + 0.1 mm (the radius, 0.1 % and its move
  // between rows) = 5.1051 mm of (0, 0) when |x| <= 3.172 mm, first at t = 0.6828 s, of (0.01, 0)
  // at 1.6828 s and of (0.02, 0) at 2.6828 s (on the rows' 0.01 s grid: 0.69, 1.69, 2.69 s);
  // (0, -0.02) and (0.02, -0.02) never (16 mm away). So two segments are machined, (0.01, 0)-(0, 0) from 1.69 s and (0.02, 0)-(0.01, 0) from
  // 2.69 s, and three stay the stock's.
  const auto& surface = d["surface"];
  CHECK(surface["points"] == 5);
  REQUIRE(surface["time"].size() == 2);
  CHECK(surface["time"][0].get<double>() == Approx(1.69));
  CHECK(surface["time"][1].get<double>() == Approx(2.69));
  REQUIRE(surface["segments"].size() == 12);
  CHECK(surface["segments"][0].get<double>() == Approx(0.01));  // (0.01, 0) -> (0, 0)
  CHECK(surface["segments"][3].get<double>() == Approx(0.0).margin(1e-12));
  CHECK(surface["stock"].size() == 18);
  CHECK(d["scene"]["tool_radius"] == 0.005);
  fs::remove_all(dir);
}

TEST_CASE("replay: a run without frames, or bad settings, is refused naming what to do", "[replay]") {
  const fs::path dir = write_run("bad", 3);
  fs::remove(dir / "frames.csv");
  try {
    robomill::replay::write_replay(dir.string());
    FAIL("no error");
  } catch (const robomill::UserError& e) {
    CHECK(std::string(e.what()).find("simulate with --frames") != std::string::npos);
    CHECK(e.exit_code == 2);
  }
  std::ofstream(dir / "frames.csv") << "t,base_x\n0,1\n";
  try {
    robomill::replay::write_replay(dir.string());
    FAIL("no error");
  } catch (const robomill::UserError& e) {
    CHECK(std::string(e.what()).find("frames.csv:1: 2 columns, frames.json lists 2 frames") != std::string::npos);
  }
  robomill::replay::ReplaySettings s;
  s.max_samples = 1;
  CHECK_THROWS_AS(robomill::replay::write_replay(dir.string(), s), robomill::UserError);
  CHECK(!fs::exists(dir / "replay.html"));
  fs::remove_all(dir);
}

TEST_CASE("replay: a hand-written model without frames refuses to record them, writing nothing", "[replay]") {
  const fs::path dir = robomill::test::scratch_dir("replay_handwritten");
  std::ofstream(dir / "case.toml") << "model = \"chain2\"\nduration = 0.1\nframes = true\n";
  robomill::CaseSpec spec = robomill::read_case_file((dir / "case.toml").string());
  const robomill::Model model = robomill::make_model(robomill::test_models::chain2::desc());
  REQUIRE(model.nframes == 0);
  try {
    robomill::run_simulation(spec, model, (dir / "out").string());
    FAIL("no error");
  } catch (const robomill::UserError& e) {
    CHECK(std::string(e.what()).find("case.toml:3: model chain2 does not describe its frames") != std::string::npos);
  }
  CHECK(!fs::exists(dir / "out"));
  fs::remove_all(dir);
}
