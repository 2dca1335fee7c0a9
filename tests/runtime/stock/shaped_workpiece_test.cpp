// The dexel workpiece of `robomill mill` for ball, bull-nose and tilted tools
// (cases/machine/ball_finish_dexel.toml), run through the CLI.
#include "stock/shaped_workpiece.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace fs = std::filesystem;
using Eigen::Vector3d;

namespace {
std::string ball_case() {
  return robomill::test::read_text(std::string(ROBOMILL_SOURCE_DIR) + "/cases/machine/ball_finish_dexel.toml");
}
robomill::test::CommandResult mill(const fs::path& dir, const std::string& text) {
  std::ofstream(dir / "case.toml") << text;
  return robomill::test::run_command(std::string(ROBOMILL_CLI) + " mill " + (dir / "case.toml").string() +
                                     " --plots none --out " + (dir / "out").string());
}
std::string replaced(std::string t, const std::string& from, const std::string& to) {
  const size_t at = t.find(from);
  REQUIRE(at != std::string::npos);
  return t.replace(at, from.size(), to);
}
}  // namespace

TEST_CASE("robomill mill: a tilted ball end mill's raster leaves the closed-form scallop", "[stock][shaped_workpiece]") {
  // Reference: the scallop of two ball passes s apart on a flat floor, h = R - sqrt(R^2 - (s/2)^2)
  // (101.0 um for R = 5 mm, s = 2 mm), whatever the lead (the ball's lowest point makes the floor),
  // within 10 %; the floor at the passes' centre lines the cut's depth, within a cell.
  const fs::path dir = robomill::test::scratch_dir("shaped_ball_raster");
  const auto r = mill(dir, ball_case());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto h = robomill::test::read_csv(dir / "out" / "stock_height.csv");
  double floor_a = 0, floor_b = 0, crest = 0;
  int n = 0;
  for (size_t i = 0; i < h.rows.size(); ++i) {
    const double x = h.number(i, "x_m"), y = h.number(i, "y_m"), z = h.number(i, "height_m");
    if (x < 0.003 || x > 0.007) continue;  // the middle of the passes: steady
    if (std::abs(y + 0.00305) < 1e-6) floor_a += z, ++n;
    if (std::abs(y + 0.00505) < 1e-6) floor_b += z;
    if (std::abs(y + 0.00405) < 1e-6) crest += z;  // midway: the cell centre on the crest
  }
  REQUIRE(n > 30);
  floor_a /= n, floor_b /= n, crest /= n;
  const double R = 0.005, s = 0.002, closed = R - std::sqrt(R * R - s * s / 4);
  const double scallop = crest - 0.5 * (floor_a + floor_b);
  std::printf("ball raster, 10 deg lead: scallop %.2f um (closed form %.2f um), floors %.2f and %.2f um deep\n",
              scallop * 1e6, closed * 1e6, -floor_a * 1e6, -floor_b * 1e6);
  CHECK(scallop == Approx(closed).epsilon(0.1));
  CHECK(floor_a == Approx(-5e-4).margin(1e-4));
  CHECK(floor_b == Approx(-5e-4).margin(1e-4));
  const auto summary = nlohmann::json::parse(robomill::test::read_text(dir / "out" / "summary.json"));
  CHECK(summary["status"] == "complete");
  CHECK(summary["stock"] == "dexel");
}

TEST_CASE("robomill mill: a tool without centre cutting that would cut with its end face stops, rows kept", "[stock][shaped_workpiece]") {
  // A flat end mill with a negative lead (the spindle behind the tip) puts its end face in the cut
  // (its chip f sin|lead| on the end edge), at 1.5 mm deep its centre too (the tip R sin 10 deg =
  // 0.87 mm above the lowest point, the heel): with centre_cutting = false the run stops there,
  // exit 3, the rows up to there written. At the case's 0.5 mm the centre stays above the part.
  const fs::path dir = robomill::test::scratch_dir("shaped_centre_cutting");
  std::string t = replaced(ball_case(), "shape = \"ball\"", "shape = \"flat\"\ncentre_cutting = false");
  t = replaced(t, "lead_deg = 10", "lead_deg = -10");
  t = replaced(t, "start = [-0.0033, -0.00305]", "start = [-0.0066, -0.00305]");  // the flat's rim outside
  const auto shallow = mill(dir, t);
  CHECK(shallow.exit_code == 0);
  t = replaced(t, "axial_depth = 5e-4", "axial_depth = 1.5e-3");
  const auto r = mill(dir, t);
  INFO(r.output);
  CHECK(r.exit_code == 3);
  CHECK(r.output.find("the tool (centre_cutting = false) would cut at its centre") != std::string::npos);
  const auto ts = robomill::test::read_csv(dir / "out" / "timeseries.csv");
  CHECK(ts.rows.size() > 10);
  // the same tool with its centre cutting runs the whole path
  const auto ok = mill(dir, replaced(t, "centre_cutting = false", "centre_cutting = true"));
  CHECK(ok.exit_code == 0);
}

TEST_CASE("the tip's height above a tilted tool's lowest point", "[stock][shaped_workpiece]") {
  // Reference: the geometry by hand. Flat: the rim's lowest point, R sin(theta) below the tip;
  // ball: the sphere's lowest point, R (1 - cos theta); bull: the torus's, r_c + (R - r_c) sin
  // theta - r_c cos theta; all zero on a vertical axis.
  using namespace robomill::stock;
  const double th = 0.3, R = 0.005;
  const Vector3d w(std::sin(th), 0, std::cos(th));
  CHECK(tip_above_lowest_point(make_end_mill(EndShape::flat, R, 0, 0.02), w) == Approx(R * std::sin(th)));
  CHECK(tip_above_lowest_point(make_end_mill(EndShape::ball, R, 0, 0.02), w) == Approx(R * (1 - std::cos(th))));
  CHECK(tip_above_lowest_point(make_end_mill(EndShape::bull, R, 0.001, 0.02), w) ==
        Approx(0.001 + 0.004 * std::sin(th) - 0.001 * std::cos(th)));
  CHECK(tip_above_lowest_point(make_end_mill(EndShape::bull, R, 0.001, 0.02), Vector3d::UnitZ()) == Approx(0).margin(1e-15));
}
