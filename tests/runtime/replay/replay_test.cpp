// robomill replay: the page's data from a run directory (the browser side: tests/replay/browser_test.sh).
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <tuple>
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

TEST_CASE("replay: a surface above the page's 40,000 segments is drawn chain by chain, without fans", "[replay]") {
  // Reference: the surface is written by hand, so the page's segments can be checked against its
  // points: every segment drawn must join two points of one chain, i and i + k (k <= the merge
  // count, the points between dropped), at its layer's height, the drawn segments of a run must
  // cover each of its segments exactly once, and none may be longer than the merge count times
  // the surface's longest segment (the triangle inequality; a segment across chains or layers, as
  // sorting by time across them and then merging made, breaks all of these).
  // A box 3 mm deep in 3 layers, 5 chains a layer: circles of 2 mm radius, 3400 points each on a
  // 10 nm lattice, four along the tool's path (all machined) and one beside it (machined on the
  // arc within the tool's reach, a quarter, the stock's elsewhere): 51,000 segments, 43,000 machined.
  const fs::path dir = robomill::test::scratch_dir("replay_fine");
  std::ofstream(dir / "frames.json") << R"({"model": "toy", "frames": [{"name": "tool", "parent": "ground", "rest_length": 0.0}]})";
  std::ofstream frames(dir / "frames.csv"), series(dir / "timeseries.csv");
  frames << "t,tool_x,tool_y,tool_z,tool_rx,tool_ry,tool_rz\n";
  series << "t,cut_x,cut_y,cut_z\n";
  for (int i = 0; i <= 6000; ++i) {  // the centre along x at 1 cm/s, below every layer's top
    const double t = 0.001 * i, x = -0.01 + 0.01 * t;
    frames << t << "," << x << ",-0.004,0,0,0,0\n";
    series << t << "," << x << ",-0.004,-0.0025\n";
  }
  std::ofstream(dir / "scene.json") << R"({"tool_frame": "tool", "tool_axis": [0, 0, 1], "tool_radius": 0.005,
    "depth_limit": 0.003, "axial_depth": 0.003, "discs": 3, "workpiece": "box", "size": [0.05, 0.02, 0.003],
    "origin": [0, 0, 0], "rotation": [1, 0, 0, 0, 1, 0, 0, 0, 1]})";
  std::ofstream(dir / "summary.json") << R"({"case": "fine.toml", "status": "complete"})";
  const int layers = 3, chains = 5, per_chain = 3400;
  // a point by its layer (from z: the layer's top, -3 mm + (d + 1) mm) and its lattice x, y
  auto key = [](double z, double x, double y) {
    return std::make_tuple(std::lround((z + 0.003) / 0.001) - 1, std::llround(x * 1e8), std::llround(y * 1e8));
  };
  std::map<std::tuple<long, long long, long long>, std::pair<int, int>> where;  // point -> (chain id, index)
  std::vector<std::vector<Eigen::Vector2d>> point(layers * chains);
  double longest = 0;
  {
    std::ofstream surface(dir / "surface.csv");
    surface << "disc,chain,x_m,y_m\n";
    char line[120];
    for (int d = 0; d < layers; ++d)
      for (int c = 0; c < chains; ++c) {
        const int id = d * chains + c;
        const Eigen::Vector2d centre(0.005 + 0.01 * c, c < 4 ? -0.004 - 0.0005 * d : -0.0105);
        for (int i = 0; i < per_chain; ++i) {
          const double a = 2 * M_PI * i / per_chain;
          const Eigen::Vector2d p(std::round((centre.x() + 0.002 * std::cos(a)) * 1e8) / 1e8,
                                  std::round((centre.y() + 0.002 * std::sin(a)) * 1e8) / 1e8);
          REQUIRE(where.emplace(key(-0.003 + (d + 1) * 0.001, p.x(), p.y()), std::make_pair(id, i)).second);
          point[id].push_back(p);
          std::snprintf(line, sizeof line, "%d,%d,%.10g,%.10g\n", d, c, p.x(), p.y());
          surface << line;
        }
        for (int i = 0; i < per_chain; ++i) longest = std::max(longest, (point[id][(i + 1) % per_chain] - point[id][i]).norm());
      }
  }
  const fs::path path = robomill::replay::write_replay(dir.string());
  const nlohmann::json surface = page_data(robomill::test::read_text(path))["surface"];
  CHECK(surface["points"] == layers * chains * per_chain);
  const int merge = surface["merged"];
  CHECK(merge == 2);  // the 51,000 segments (at most) into the 40,000 budget
  const auto& time = surface["time"];
  // covered[id][i]: how often segment i -> i + 1 of chain id is drawn, as machined (1) or stock (100)
  std::vector<std::vector<int>> covered(layers * chains, std::vector<int>(per_chain, 0));
  auto walk = [&](const nlohmann::json& xyz, int weight) {
    REQUIRE(xyz.size() % 6 == 0);
    for (size_t s = 0; s < xyz.size(); s += 6) {
      const auto a = where.find(key(xyz[s + 2].get<double>(), xyz[s].get<double>(), xyz[s + 1].get<double>()));
      const auto b = where.find(key(xyz[s + 5].get<double>(), xyz[s + 3].get<double>(), xyz[s + 4].get<double>()));
      REQUIRE(a != where.end());
      REQUIRE(b != where.end());
      const int id = a->second.first, d = id / chains;
      INFO("segment " << s / 6 << ": chain " << id << " point " << a->second.second << " to chain " << b->second.first
                      << " point " << b->second.second);
      REQUIRE(b->second.first == id);  // one chain (so one layer)
      const int step = (b->second.second - a->second.second + per_chain) % per_chain;
      REQUIRE(step >= 1);
      REQUIRE(step <= merge);  // consecutive points of the chain, the dropped ones between
      const double z = -0.003 + (d + 1) * 0.001;
      CHECK(xyz[s + 2].get<double>() == Approx(z).margin(1e-12));
      CHECK(xyz[s + 5].get<double>() == Approx(z).margin(1e-12));
      const double length = std::hypot(xyz[s + 3].get<double>() - xyz[s].get<double>(), xyz[s + 4].get<double>() - xyz[s + 1].get<double>());
      CHECK(length <= merge * longest * (1 + 1e-6));
      for (int k = 0; k < step; ++k) covered[id][(a->second.second + k) % per_chain] += weight;
    }
  };
  walk(surface["segments"], 1);
  walk(surface["stock"], 100);
  REQUIRE(time.size() * 6 == surface["segments"].size());
  CHECK(time.size() <= 40000 + 2 * layers * chains);  // the budget, give or take a run's remainder
  for (size_t s = 1; s < time.size(); ++s) REQUIRE(time[s - 1].get<double>() <= time[s].get<double>());  // the draw range
  // every segment drawn exactly once; the chains on the path all machined, the one beside it both
  long machined = 0, stock = 0;
  for (int id = 0; id < layers * chains; ++id)
    for (int i = 0; i < per_chain; ++i) {
      INFO("chain " << id << " segment " << i);
      REQUIRE((covered[id][i] == 1 || covered[id][i] == 100));
      if (id % chains < 4) CHECK(covered[id][i] == 1);
      (covered[id][i] == 1 ? machined : stock) += 1;
    }
  INFO(machined << " machined, " << stock << " stock segments");
  CHECK(machined > 40000);
  CHECK(stock > 1000);
  CHECK(machined + stock == layers * chains * per_chain);
  fs::remove_all(dir);
}
