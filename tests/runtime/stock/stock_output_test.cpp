#include "stock/stock_output.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <tuple>

#include "test_support.hpp"

using namespace robomill::stock;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {
using Key = std::tuple<double, double, double>;
Key key(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }
}  // namespace

TEST_CASE("the stock mesh is closed and holds the dexel volume", "[stock][stock_output]") {
  // Reference: a closed oriented mesh meets every directed edge as often as its reverse; its
  // enclosed volume (divergence theorem) is the z lines' volume. A stock cut by a tilted flat end
  // mill slot, a ball pocket and a through hole (segments split, columns emptied).
  DexelStock s({Vector2d(0, -0.012), Vector2d(0.015, -0.012), Vector2d(0.015, 0), Vector2d(0, 0)}, -0.006, 0, 2e-4);
  const EndMill flat = make_end_mill(EndShape::flat, 0.003, 0, 0.02);
  const EndMill ball = make_end_mill(EndShape::ball, 0.002, 0, 0.02);
  const Vector3d tilt = Vector3d(0.3, 0.2, 1).normalized();
  s.remove(flat, {Vector3d(0.002, -0.004, -0.002), tilt});
  s.remove_move(flat, {Vector3d(0.002, -0.004, -0.002), tilt}, {Vector3d(0.013, -0.006, -0.001), tilt});
  s.remove_move(ball, {Vector3d(0.007, -0.009, 0.001), Vector3d::UnitZ()}, {Vector3d(0.009, -0.009, -0.003), Vector3d::UnitZ()});
  s.remove_move(ball, {Vector3d(0.004, -0.010, 0.004), Vector3d::UnitX()}, {Vector3d(0.004, -0.010, -0.004), Vector3d::UnitX()});
  s.remove_move(flat, {Vector3d(0.012, -0.010, -0.010), Vector3d::UnitZ()}, {Vector3d(0.012, -0.010, -0.009), Vector3d::UnitZ()});
  const auto mesh = stock_mesh(s);
  std::map<std::pair<Key, Key>, int> edges;
  for (const auto& t : mesh)
    for (int i = 0; i < 3; ++i) ++edges[{key(t[size_t(i)]), key(t[size_t((i + 1) % 3)])}];
  long unmatched = 0;
  for (const auto& [e, n] : edges) {
    auto r = edges.find({e.second, e.first});
    if (r == edges.end() || r->second != n) ++unmatched;
  }
  CHECK(unmatched == 0);
  CHECK(mesh_volume(mesh) == Approx(s.volume(2)).epsilon(1e-9));
  CHECK(s.removed_volume() > 1e-8);

  const auto dir = robomill::test::scratch_dir("stock_output");
  write_stock_stl(s, (dir / "stock.stl").string());
  CHECK(std::filesystem::file_size(dir / "stock.stl") == 84 + 50 * mesh.size());
  write_stock_height_csv(s, (dir / "stock_height.csv").string());
  std::ifstream in(dir / "stock_height.csv");
  std::string line;
  std::getline(in, line);
  CHECK(line == "x_m,y_m,height_m");
  int rows = 0, holes = 0;
  while (std::getline(in, line)) ++rows, holes += line.find("nan") != std::string::npos;
  CHECK(rows == s.cells(0) * s.cells(1));
  CHECK(holes > 0);  // the through hole
}
