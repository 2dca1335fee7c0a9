// The workpiece interface through `robomill mill`: the same case on the layered surface and on
// the dexel stock (cases/machine/slot_dexel.toml).
#include "stock/workpiece.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace fs = std::filesystem;
using Eigen::Vector3d;

namespace {
struct Run {
  Vector3d mean = Vector3d::Zero();
  nlohmann::json summary;
};
// Mean force over 30 whole revolutions (81 steps each: 27 a tooth period) from the tool centre at
// x = 6 mm on, where the slot is steady (the tool wholly in the block).
Run mill(const fs::path& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / (name + ".toml")) << text;
  const auto r = robomill::test::run_command(std::string(ROBOMILL_CLI) + " mill " + (dir / (name + ".toml")).string() +
                                             " --plots wait --out " + (dir / name).string());  // the PNG is checked
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto ts = robomill::test::read_csv(dir / name / "timeseries.csv");
  size_t i0 = 0;
  while (i0 < ts.rows.size() && ts.number(i0, "tool_x_m") < 0.006) ++i0;
  const size_t n = 30 * 81;
  REQUIRE(i0 + n <= ts.rows.size());
  Run out;
  for (size_t i = i0; i < i0 + n; ++i)
    out.mean += Vector3d(ts.number(i, "Fx_N"), ts.number(i, "Fy_N"), ts.number(i, "Fz_N")) / double(n);
  out.summary = nlohmann::json::parse(robomill::test::read_text(dir / name / "summary.json"));
  return out;
}
}  // namespace

TEST_CASE("robomill mill on the dexel stock: the layered surface's mean forces and the slot's volume", "[stock][workpiece]") {
  // References: the layered surface on the same case (the same stiff machine, law, tool and
  // path): mean forces within 2 % of their magnitude; the removed volume of the slot by hand,
  // 2 R d L + pi R^2 d / 2 (12 mm of full slot in the block and the half disc at its end), within
  // 1 % for both (the dexel's last tooth period leaves up to a feed per tooth of the slot's end).
  const fs::path dir = robomill::test::scratch_dir("workpiece_mill");
  const std::string dexel = robomill::test::read_text(std::string(ROBOMILL_SOURCE_DIR) + "/cases/machine/slot_dexel.toml");
  std::string layered = dexel;
  for (const char* key : {"stock = \"dexel\"\n", "resolution = 1e-4"}) {
    const size_t at = layered.find(key);
    REQUIRE(at != std::string::npos);
    layered.erase(at, layered.find('\n', at) + 1 - at);
  }
  const Run d = mill(dir, "dexel", dexel), l = mill(dir, "layered", layered);
  INFO("dexel (" << d.mean.transpose() << ") N, layered (" << l.mean.transpose() << ") N");
  std::printf("robomill mill slot: dexel (%.2f, %.2f, %.2f) N, layered (%.2f, %.2f, %.2f) N\n", d.mean.x(), d.mean.y(),
              d.mean.z(), l.mean.x(), l.mean.y(), l.mean.z());
  CHECK((d.mean - l.mean).norm() <= 0.02 * l.mean.norm());
  CHECK(l.mean.norm() > 50);  // a slot of 1 mm in Al 7075 at 0.05 mm per tooth: about 66 N
  const double R = 0.005, depth = 1e-3, volume = 2 * R * depth * 0.012 + M_PI * R * R * depth / 2;
  CHECK(d.summary["stock"] == "dexel");
  CHECK(l.summary["stock"] == "layered");
  CHECK(double(d.summary["removed_volume_m3"]) == Approx(volume).epsilon(0.01));
  CHECK(double(l.summary["removed_volume_m3"]) == Approx(volume).epsilon(0.01));
  CHECK(fs::file_size(dir / "dexel" / "stock.stl") > 84);
  CHECK_FALSE(fs::exists(dir / "dexel" / "surface.csv"));
  CHECK(fs::exists(dir / "layered" / "surface.csv"));
  CHECK(fs::file_size(dir / "dexel" / "stock_height.png") > 1000);  // drawn by tools/plot_stock_height.py
  const auto h = robomill::test::read_csv(dir / "dexel" / "stock_height.csv");
  double lowest = 0;
  for (size_t i = 0; i < h.rows.size(); ++i) lowest = std::min(lowest, h.number(i, "height_m"));
  CHECK(lowest == Approx(-depth).margin(1e-9));  // the slot's floor
}

TEST_CASE("robomill mill refuses bad dexel stock keys with the file and line", "[stock][workpiece]") {
  const fs::path dir = robomill::test::scratch_dir("workpiece_bad");
  const std::string text = robomill::test::read_text(std::string(ROBOMILL_SOURCE_DIR) + "/cases/machine/slot_dexel.toml");
  auto run = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    std::ofstream(dir / "case.toml") << t;
    return robomill::test::run_command(std::string(ROBOMILL_CLI) + " mill " + (dir / "case.toml").string() + " --out " +
                                       (dir / "out").string());
  };
  const auto bad_stock = run("stock = \"dexel\"", "stock = \"voxel\"");
  CHECK(bad_stock.exit_code == 2);
  CHECK(bad_stock.output.find("case.toml:28: 'stock' must be \"layered\" or \"dexel\" (got \"voxel\")") != std::string::npos);
  const auto zero = run("resolution = 1e-4", "resolution = 0");
  CHECK(zero.exit_code == 2);
  CHECK(zero.output.find("case.toml:29: 'resolution' must be positive") != std::string::npos);
  const auto coarse = run("resolution = 1e-4", "resolution = 0.003");
  CHECK(coarse.exit_code == 2);
  CHECK(coarse.output.find("case.toml:29: 'resolution' is more than a quarter of the tool diameter") != std::string::npos);
  const auto layered = run("stock = \"dexel\"", "stock = \"layered\"");
  CHECK(layered.exit_code == 2);
  CHECK(layered.output.find("case.toml:29: 'resolution' is the dexel stock's") != std::string::npos);
  const auto inside = run("start = [-0.0052, -0.010]", "start = [0.005, -0.010]");
  CHECK(inside.exit_code == 2);
  CHECK(inside.output.find("the tool starts in the material at x = 5 mm, y = -10 mm") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "out"));
}

TEST_CASE("regeneration on the dexel stock: stable below the SDM lobe, chatter above, as on the layered surface", "[stock][workpiece]") {
  // Reference: the semi-discretization's critical depth (Insperger & Stepan; `robomill lobes
  // --method sdm`) of the same tool, law and mode (922 Hz, 1.1 % damping, 1.34e6 N/m in x and y:
  // the 1-DOF benchmark's mode) at 6000 rpm, slotting: 0.153 mm. The chip on the dexel stock is
  // what the previous teeth left in it, so its time-domain verdict must be stable at 0.65 of that
  // depth and chatter at 1.3 of it, as the layered surface's is.
  const fs::path dir = robomill::test::scratch_dir("workpiece_regeneration");
  std::string text = robomill::test::read_text(std::string(ROBOMILL_SOURCE_DIR) + "/cases/machine/slot_dexel.toml");
  auto set = [&](std::string& t, const std::string& key, const std::string& value) {
    const size_t at = t.find("\n" + key + " = ");
    REQUIRE(at != std::string::npos);
    t.replace(at + 1, t.find('\n', at + 1) - at - 1, key + " = " + value);
  };
  set(text, "x", "[{ frequency = 922.0, damping_ratio = 0.011, stiffness = 1.34e6 }]");
  set(text, "y", "[{ frequency = 922.0, damping_ratio = 0.011, stiffness = 1.34e6 }]");
  set(text, "steps_per_mode_period", "32");
  set(text, "segments", "[{ line = [0.008, -0.010] }]");
  // the SDM reference on the same tables with a straight slot [cut]
  std::string cut = text.substr(0, text.find("[workpiece]")) +
                    "[cut]\nradial_depth = 0.010\nmilling = \"down\"\nfeed_per_tooth = 5e-5\naxial_depth = 1e-4\n"
                    "spindle_speed_rpm = 6000\n\n" + text.substr(text.find("[simulation]"));
  std::ofstream(dir / "cut.toml") << cut;
  const auto lobes = robomill::test::run_command(std::string(ROBOMILL_CLI) + " lobes " + (dir / "cut.toml").string() +
                                                 " --method sdm --speeds 6000:6000:1 --depth-max 1e-3 --quiet --out " +
                                                 (dir / "lobes").string());
  INFO(lobes.output);
  REQUIRE(lobes.exit_code == 0);
  const double critical = robomill::test::read_csv(dir / "lobes" / "lobes.csv").number(0, "critical_depth_m");
  CHECK(critical == Approx(1.53e-4).epsilon(0.02));
  for (double factor : {0.65, 1.3}) {
    std::string t = text;
    char depth[32];
    std::snprintf(depth, sizeof depth, "%.6g", factor * critical);
    set(t, "axial_depth", depth);
    set(t, "max_disc_thickness", depth);
    std::string layered = t;
    set(layered, "stock", "\"layered\"");
    layered.erase(layered.find("resolution = "), layered.find('\n', layered.find("resolution = ")) + 1 - layered.find("resolution = "));
    for (const auto& [name, body] : {std::pair{std::string("dexel"), t}, std::pair{std::string("layered"), layered}}) {
      std::ofstream(dir / (name + ".toml")) << body;
      const auto r = robomill::test::run_command(std::string(ROBOMILL_CLI) + " mill " + (dir / (name + ".toml")).string() +
                                                 " --out " + (dir / name).string());
      INFO(name << " at " << factor << " x the critical depth: " << r.output);
      REQUIRE(r.exit_code == 0);
      const auto summary = nlohmann::json::parse(robomill::test::read_text(dir / name / "summary.json"));
      CHECK(summary["verdict"] == (factor < 1 ? "stable" : "chatter"));
    }
  }
}
