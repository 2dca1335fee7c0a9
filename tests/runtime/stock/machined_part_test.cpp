// The machined part a user gets from a dexel run (stock.stl, stock_height.csv, summary.json), read
// from the files alone (tests/machined_part.hpp): `robomill mill` on
// cases/machine/ball_finish_dexel.toml, a tilted ball end mill's two raster passes.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "machined_part.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

TEST_CASE("robomill mill: the ball raster's stock.stl is a closed mesh enclosing the stock less the removed volume, "
          "its scallop the closed form's",
          "[stock][stl]") {
  const fs::path dir = robomill::test::scratch_dir("machined_part_ball");
  const auto r = robomill::test::run_command(std::string(ROBOMILL_CLI) + " mill " + ROBOMILL_SOURCE_DIR +
                                             "/cases/machine/ball_finish_dexel.toml --plots none --out " +
                                             (dir / "out").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto summary = nlohmann::json::parse(robomill::test::read_text(dir / "out" / "summary.json"));
  const double removed = summary["removed_volume_m3"].get<double>();
  const robomill::test::StlMesh part = robomill::test::read_binary_stl(dir / "out" / "stock.stl");

  // (1) Closed and oriented: every directed edge met as often by its reverse (docs/stock.md's
  // criterion), the triangles without area left out (walls between columns whose tops differ by
  // less than a float's resolution: the STL stores floats) and the edges shared by four faces
  // (columns touching along a vertical edge) counted: both reported, not checked.
  CHECK(part.closed_and_oriented());
  std::printf("ball raster: stock.stl has %zu triangles, %zu without area, %zu edges shared by four faces\n",
              part.triangles.size(), part.degenerate_count(), part.edges().non_manifold);

  // (2) Reference: conservation of material. The part's volume by the divergence theorem over the
  // STL's triangles equals the stock's (the case's 10 x 9 mm block, its top at z = 0: the box the
  // STL's bounds span, the cut leaving the block's four sides and its bottom) less summary.json's
  // removed volume. Tolerance 1e-6 of the stock: the STL's float vertices (2^-24 relative).
  const Eigen::AlignedBox3d box = part.bounds();
  CHECK(box.min().x() == Approx(0).margin(1e-7));
  CHECK(box.max().x() == Approx(0.010).margin(1e-7));
  CHECK(box.min().y() == Approx(-0.009).margin(1e-7));
  CHECK(box.max().y() == Approx(0).margin(1e-7));
  CHECK(box.max().z() == Approx(0).margin(1e-7));
  const double stock = box.volume(), enclosed = part.volume();
  std::printf("ball raster: stock.stl encloses %.4f mm^3; stock %.4f mm^3 - removed %.4f mm^3 = %.4f mm^3 (%.1e of the stock)\n",
              enclosed * 1e9, stock * 1e9, removed * 1e9, (stock - removed) * 1e9, (enclosed - stock + removed) / stock);
  CHECK(removed > 0);
  CHECK(enclosed == Approx(stock - removed).margin(1e-6 * stock));

  // (3) Reference: the scallop of two ball passes s = 2 mm apart on a flat floor, h = R - sqrt(R^2
  // - (s/2)^2) = 101.0 um for R = 5 mm, whatever the lead, within 10 % (the criterion).
  // Measured on the STL's upward faces, the part's top over each 0.1 mm cell: over x from 3 to 7 mm
  // (the passes' steady middle), the crest midway (y = -4.05 mm, a cell centre) less the mean of
  // the two floors under the passes' centre lines (y = -3.05, -5.05 mm).
  const double cell = 1e-4;
  const auto top = part.top_heights(0, -0.009, cell);
  auto row_mean = [&](double y) {
    const int j = int(std::floor((y + 0.009) / cell));
    double sum = 0;
    int n = 0;
    for (const auto& [key, z] : top)
      if (key.second == j && (key.first + 0.5) * cell > 0.003 && (key.first + 0.5) * cell < 0.007) sum += z, ++n;
    REQUIRE(n == 40);
    return sum / n;
  };
  const double crest = row_mean(-0.00405), floors = 0.5 * (row_mean(-0.00305) + row_mean(-0.00505));
  const double R = 0.005, s = 0.002, closed = R - std::sqrt(R * R - s * s / 4);
  std::printf("ball raster on stock.stl: scallop %.2f um (closed form %.2f um), floors %.2f um deep\n",
              (crest - floors) * 1e6, closed * 1e6, -floors * 1e6);
  CHECK(crest - floors == Approx(closed).epsilon(0.1));

  // (4) The two outputs describe one part: stock_height.csv's height at every cell centre is the
  // STL's top over that cell (to the float the STL stores).
  const auto h = robomill::test::read_csv(dir / "out" / "stock_height.csv");
  REQUIRE(h.rows.size() == top.size());
  double worst = 0;
  size_t found = 0;
  for (size_t i = 0; i < h.rows.size(); ++i) {
    const std::pair<int, int> key(int(std::floor(h.number(i, "x_m") / cell)),
                                  int(std::floor((h.number(i, "y_m") + 0.009) / cell)));
    const auto it = top.find(key);
    if (it == top.end()) continue;
    ++found;
    worst = std::max(worst, std::abs(it->second - h.number(i, "height_m")));
  }
  CHECK(found == h.rows.size());
  CHECK(worst < 1e-8);
}
