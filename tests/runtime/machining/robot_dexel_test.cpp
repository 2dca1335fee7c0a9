// Robot runs on the dexel stock ([milling] stock = "dexel", docs/stock.md): the robot loop talks to
// the stock through stock::Workpiece as it does to the layered surface.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <vector>

#include "loaded_case.hpp"
#include "machining/robot_machining.hpp"
#include "replay/replay.hpp"
#include "stock/stock_output.hpp"
#include "test_support.hpp"

using namespace robomill;
namespace fs = std::filesystem;

namespace {
struct Run {
  SimulationSummary summary;
  Eigen::Vector3d slot_force = Eigen::Vector3d::Zero();  // mean over the entry slot's steady part, N
  double removed = 0;                                    // m^3, summary.json's
  double swept = 0;  // m^3, the flat end mill's swept volume along the tool tip's own path
  std::map<std::string, double> summary_values;
  double deepest_tip = 0;  // m, the lowest cut_z while over the box
  fs::path dir;
};

// The volume below the top face z = 0 of the box [0, 0.06] x [-0.04, 0] that a flat end mill of
// radius R with its axis along z sweeps along the tips `tips` (workpiece frame, m): on a 0.05 mm
// grid, each cell cut down to the deepest tip whose end face covered it. The reference for the
// removal: the tool's own path (the robot's path error and depth wander) in closed form.
double swept_volume(const std::vector<Eigen::Vector3d>& tips, double R) {
  const double h = 5e-5;
  const int nx = int(0.06 / h), ny = int(0.04 / h);
  std::vector<double> floor(size_t(nx) * ny, 0.0);
  for (const Eigen::Vector3d& c : tips) {
    if (c.z() >= 0) continue;
    const int i0 = std::max(0, int((c.x() - R) / h)), i1 = std::min(nx - 1, int((c.x() + R) / h) + 1);
    const int j0 = std::max(0, int((c.y() + 0.04 - R) / h)), j1 = std::min(ny - 1, int((c.y() + 0.04 + R) / h) + 1);
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j) {
        const double x = (i + 0.5) * h, y = -0.04 + (j + 0.5) * h;
        if ((x - c.x()) * (x - c.x()) + (y - c.y()) * (y - c.y()) <= R * R)
          floor[size_t(i) * ny + j] = std::min(floor[size_t(i) * ny + j], c.z());
      }
  }
  double v = 0;
  for (double f : floor) v -= f * h * h;
  return v;
}

Run run_pocket(bool dexel) {
  test::LoadedCase lc = test::load_case(test::source("cases/robot6/pocket_al7075.toml"));
  if (dexel) {  // the reader's defaults for stock = "dexel"
    lc.machining.milling->dexel = true;
    lc.machining.milling->resolution = lc.machining.milling->tool.diameter / 100;
    lc.machining.milling->flute_length = 3 * lc.machining.milling->tool.diameter;
  }
  Run r;
  r.dir = test::scratch_dir(dexel ? "robot_pocket_dexel" : "robot_pocket_layered");
  lc.spec.record_frames = dexel;  // for the replay
  machining::RobotMachining job(lc.machining, lc.spec, lc.model);
  if (dexel) replay::write_scene_json(r.dir.string(), *job.scene());
  r.summary = run_simulation(lc.spec, lc.model, r.dir.string(), job.inputs(), &job);
  job.write_outputs(r.dir.string());
  const test::CsvTable c = test::read_csv(r.dir / "timeseries.csv");
  const Eigen::Vector3d origin = lc.machining.milling->pose_origin;  // the workpiece frame is a translation
  long n = 0;
  std::vector<Eigen::Vector3d> tips;
  for (size_t row = 0; row < c.rows.size(); ++row) {
    tips.emplace_back(c.number(row, "cut_x"), c.number(row, "cut_y"), c.number(row, "cut_z"));
    if (tips.back().x() > 0 && tips.back().x() < 0.06 && tips.back().y() < 0 && tips.back().y() > -0.04)
      r.deepest_tip = std::min(r.deepest_tip, tips.back().z());
    const double x = 1e3 * (c.number(row, "tcp_x") - origin.x()), y = 1e3 * (c.number(row, "tcp_y") - origin.y());
    // the entry slot along y = -20 mm, the tool whole in the material and at its feed
    if (!(x > 3 && x < 13 && std::abs(y + 20) < 0.5)) continue;
    r.slot_force += Eigen::Vector3d(c.number(row, "Fx"), c.number(row, "Fy"), c.number(row, "Fz")), ++n;
  }
  REQUIRE(n > 500);
  r.slot_force /= double(n);
  r.swept = swept_volume(tips, 0.5 * lc.machining.milling->tool.diameter);
  for (const auto& [key, value] : job.summary_values()) r.summary_values[key] = value;
  r.removed = r.summary_values.at("removed_volume_m3");
  return r;
}
}  // namespace

TEST_CASE("the robot's G-code pocket on the dexel stock: the layered surface's slot forces within 2 %, the swept volume",
          "[machining][robot6][dexel]") {
  // References: (1) the layered surface (the seed's eraser of matter, checked against Altintas'
  // closed-form slot forces in pocket_job_test.cpp) on the same whole run: the mean forces of the
  // entry slot's steady part within 2 % of the force's magnitude, the criterion; (2) the
  // removed volume against the closed form of the flat end mill swept along the tool tip's own
  // path (the robot's path error and depth wander included, every step's row), within 0.5 %.
  const Run layered = run_pocket(false), dexel = run_pocket(true);
  for (const Run* r : {&layered, &dexel}) {
    INFO("status " << r->summary.status << ": " << r->summary.message);
    REQUIRE(r->summary.status == "complete");
  }
  WARN("slot force, N: dexel (" << dexel.slot_force.transpose() << "), layered (" << layered.slot_force.transpose()
                                << "); removed volume dexel " << dexel.removed * 1e9 << " mm^3, swept "
                                << dexel.swept * 1e9 << " mm^3, layered " << layered.removed * 1e9 << " mm^3");
  CHECK((dexel.slot_force - layered.slot_force).norm() <= 0.02 * layered.slot_force.norm());
  CHECK(dexel.removed == Approx(dexel.swept).epsilon(0.005));
  // the outputs of a dexel run: the machined part (a closed mesh enclosing the removed volume's
  // complement) and its height map; no surface.csv
  CHECK(fs::exists(dexel.dir / "stock.stl"));
  CHECK(fs::exists(dexel.dir / "stock_height.csv"));
  CHECK_FALSE(fs::exists(dexel.dir / "surface.csv"));
  CHECK(dexel.summary_values.at("failed_surface_updates") == 0);
  // the replay draws the stock's height map: every third of the 600 x 400 lines, its deepest
  // point the deepest tip's (the floor the tool left, within the 1 um the end face may wander)
  const std::string page = test::read_text(replay::write_replay(dexel.dir.string()));
  const size_t at = page.find("\"stock_height\":{\"nx\":200,\"ny\":134,");
  REQUIRE(at != std::string::npos);
  const size_t h0 = page.find("\"h\":[", at) + 5, h1 = page.find(']', h0);
  double deepest = 0;
  for (size_t i = h0; i < h1;) {
    const size_t j = std::min(page.find(',', i), h1);
    const std::string v = page.substr(i, j - i);
    if (v != "null") deepest = std::min(deepest, std::stod(v));
    i = j + 1;
  }
  CHECK(deepest == Approx(dexel.deepest_tip).margin(2e-6));
  fs::remove_all(layered.dir);
  fs::remove_all(dexel.dir);
}

