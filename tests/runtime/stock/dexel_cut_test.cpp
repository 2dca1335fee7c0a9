#include "stock/dexel_cut.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "core/error.hpp"
#include "milling/surface.hpp"

using namespace robomill::stock;
namespace mil = robomill::milling;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {
// The book's Al 7075-T6 coefficients (Altintas, Manufacturing Automation, 2nd ed.), as in
// cases/robot6/pocket_al7075.toml.
mil::CuttingLaw al7075() {
  mil::CuttingLaw law;
  law.Ktc = 796e6, law.Krc = 168.8e6, law.Kac = 222e6;
  law.Kte = 27.7e3, law.Kre = 30.8e3, law.Kae = 1.8e3;
  return law;
}
mil::ToolGeometry pocket_tool(double helix) {
  mil::ToolGeometry g;
  g.diameter = 0.01, g.teeth = 3, g.helix_angle = helix, g.rotation = mil::Rotation::clockwise;
  return g;
}

struct Means {
  Vector3d layered = Vector3d::Zero(), dexel = Vector3d::Zero();
  double peak_chip = 0;  // the dexel's largest chip over the averaged revolutions
};

// The same rigid cut on both workpieces: the tool centre moves along +x at 0.05 mm per tooth from
// outside the 30 x 20 mm block into it, its centre at height yc (the block is y in [-0.02, 0]), 1 mm
// deep, 40 steps a revolution; the force at each step's pose is taken before that step's sweep
// is removed (as the run loop does), at angles half a step off the teeth's entry and exit.
Means same_cut(double yc, double helix, int revolutions_averaged) {
  const double R = 0.005, fz = 0.05e-3, depth = 0.001;
  const int teeth = 3, spr = 40;
  const mil::CuttingLaw law = al7075();
  const auto g = pocket_tool(helix);
  // layered surface: 10 discs of 0.1 mm
  const mil::Tool tool = mil::make_tool(g, depth, 1e-4);
  mil::Surface surface(mil::Surface::rectangle(0.03, 0.02), tool.discs, R / 4);
  mil::ForceWorkspace ws(tool);
  mil::EraseWorkspace ews;
  // dexel stock: 3 mm thick, 0.1 mm cells, the tip 1 mm below the top
  const std::vector<Vector2d> box = {Vector2d(0, -0.02), Vector2d(0.03, -0.02), Vector2d(0.03, 0), Vector2d(0, 0)};
  DexelStock stock(box, -0.003, 0, 1e-4);
  const DexelCutter cutter = make_dexel_cutter(make_end_mill(EndShape::flat, R, 0, 0.005), g);
  DexelChips chips;
  const double dtheta = 2 * M_PI / spr, dx = fz * teeth / spr;
  const double x0 = -R - 1e-4;
  const int warmup = int(std::ceil((2 * R + 1e-4) / (fz * teeth))) + 2;  // revolutions to full engagement
  const int total = (warmup + revolutions_averaged) * spr;
  Means m;
  double th_prev = -0.5 * dtheta;
  Vector2d c_prev(x0 - 0.5 * dx, yc);
  for (int i = 1; i <= total; ++i) {
    const double th = (i - 0.5) * dtheta;
    const Vector2d c(x0 + (i - 0.5) * dx, yc);
    const Vector3d Fl = mil::cutting_force(tool, law, surface, th, Vector3d(c.x(), c.y(), 0), ws);
    const Vector3d tip(c.x(), c.y(), -depth), tip_prev(c_prev.x(), c_prev.y(), -depth);
    const Vector3d Fd = dexel_cutting_force(stock, cutter, law, th, tip, chips);
    if (i > total - revolutions_averaged * spr) {
      m.layered += Fl / (revolutions_averaged * spr);
      m.dexel += Fd / (revolutions_averaged * spr);
      m.peak_chip = std::max(m.peak_chip, chips.chip.maxCoeff());
    }
    mil::erase_swept(tool, surface, th_prev, c_prev, th, c, M_PI / 180, 0.2 * M_PI / 180, ews);
    remove_swept_by_teeth(stock, cutter, th_prev, tip_prev, th, tip);
    th_prev = th, c_prev = c;
  }
  return m;
}

// Within rel of the layered force's magnitude (the difference vector), and each component
// reported.
void check_close(const Vector3d& got, const Vector3d& want, double rel) {
  INFO("dexel (" << got.transpose() << ") N, layered (" << want.transpose() << ") N");
  CHECK((got - want).norm() <= rel * want.norm());
}
}  // namespace

TEST_CASE("mean forces of a flat end mill on the dexel stock equal the layered surface's", "[stock][dexel_cut]") {
  // Reference: the layered surface (milling/surface.hpp, itself checked against Altintas' closed
  // form in forces_test.cpp) on the same rigid cut, same law, same tool: a slot and a half-
  // immersion down-milling cut (the tool centre on the block's edge), straight and 30 deg helix.
  for (double helix : {0.0, M_PI / 6}) {
    for (double yc : {-0.01, 0.0}) {
      const Means m = same_cut(yc, helix, 6);
      INFO("helix " << helix * 180 / M_PI << " deg, centre at y = " << yc * 1e3 << " mm");
      std::printf("helix %.0f deg, y = %.0f mm: dexel (%.2f, %.2f, %.2f) N, layered (%.2f, %.2f, %.2f) N, "
                  "peak chip %.2f um\n",
                  helix * 180 / M_PI, yc * 1e3, m.dexel.x(), m.dexel.y(), m.dexel.z(), m.layered.x(), m.layered.y(),
                  m.layered.z(), m.peak_chip * 1e6);
      check_close(m.dexel, m.layered, 0.02);
      // Reference: the chip of a rigid tool is f sin(phi) (Martellotti), at most the feed per tooth
      CHECK(m.peak_chip == Approx(0.05e-3).epsilon(0.03));
    }
  }
}

TEST_CASE("the cut on the dexel stock refuses what it does not model yet", "[stock][dexel_cut]") {
  CHECK_THROWS_AS(make_dexel_cutter(make_end_mill(EndShape::ball, 0.005, 0, 0.02), pocket_tool(0)), robomill::UserError);
  auto g = pocket_tool(0);
  g.runout_offset = 1e-5;
  CHECK_THROWS_AS(make_dexel_cutter(make_end_mill(EndShape::flat, 0.005, 0, 0.02), g), robomill::UserError);
}
