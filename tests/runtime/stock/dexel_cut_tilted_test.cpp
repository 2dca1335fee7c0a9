// The general edge model of stock/dexel_cut.hpp on tilted ball and bull-nose end mills: the mean
// force of a rigid, steady slot on the dexel stock against an independent numerical integration of
// the same force law on the tilted tool (docs/stock.md, "The general edge model").
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

#include "stock/dexel_cut.hpp"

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

// A tilted slot: a 10 mm clockwise end mill, its axis `w` fixed, the tip moving along +x at
// fz per tooth, `depth` the lowest point of the tool below the top face z = 0 of the block
// [0, 0.04] x [-0.02, 0] x [-0.006, 0], the slot's centre line y = -0.01.
struct TiltedSlot {
  EndShape shape = EndShape::ball;
  double R = 0.005, rc = 0.005, flute = 0.008;
  int teeth = 2;
  double helix = M_PI / 6;
  Vector3d w = Vector3d::UnitZ();
  double depth = 0.002, fz = 0.05e-3;
  // the tip at `depth` less its height above the solid's lowest point for the axis w at an angle a
  // from z (by hand: the torus's r_c + (R - r_c) sin a - r_c cos a; R (1 - cos a) for a ball, r_c = R)
  double tip_z() const {
    const double ca = w.z(), sa = std::sqrt(std::max(0.0, 1 - ca * ca));
    return -depth + rc + (R - rc) * sa - rc * ca;
  }
};

// The dexel run: the stock first cleared by the tool's whole solid from x = -6 mm up to the start
// (x = 12 mm), then 40 steps a revolution, 2 revolutions to settle the chips and 4 averaged; the
// force at each step's pose is taken before that step's sweep is removed (as the run loops do),
// at spindle angles half a step off the teeth's entry and exit.
Vector3d dexel_mean(const TiltedSlot& s, const mil::CuttingLaw& law) {
  const std::vector<Vector2d> box = {Vector2d(0, -0.02), Vector2d(0.04, -0.02), Vector2d(0.04, 0), Vector2d(0, 0)};
  DexelStock stock(box, -0.006, 0, 1e-4);
  mil::ToolGeometry g;
  g.diameter = 2 * s.R, g.teeth = s.teeth, g.helix_angle = s.helix, g.rotation = mil::Rotation::clockwise;
  const EndMill mill = make_end_mill(s.shape, s.R, s.shape == EndShape::bull ? s.rc : 0, s.flute);
  const DexelCutter cutter = make_dexel_cutter(mill, g);
  const int spr = 40, warm = 2, averaged = 4;
  const double dtheta = 2 * M_PI / spr, dx = s.fz * s.teeth / spr, x0 = 0.012, y = -0.01;
  ToolPose p;
  p.axis = s.w;
  ToolPose approach = p;
  approach.tip = Vector3d(-0.006, y, s.tip_z());
  p.tip = Vector3d(x0, y, s.tip_z());
  stock.remove_move(mill, approach, p);
  DexelChips chips;
  Vector3d mean = Vector3d::Zero();
  ToolPose prev = p;
  double th_prev = 0;
  for (int i = 1; i <= (warm + averaged) * spr; ++i) {
    const double th = (i + 0.5) * dtheta;
    p.tip = Vector3d(x0 + i * dx, y, s.tip_z());
    const Vector3d F = dexel_cutting_force(stock, cutter, law, th, p, chips);
    if (i > warm * spr) mean += F / (averaged * spr);
    remove_swept_by_teeth(stock, cutter, i == 1 ? th - dtheta : th_prev, prev, th, p);
    th_prev = th, prev = p;
  }
  return mean;
}

// REFERENCE (independent of the stock): the mean force of the same rigid, steady slot, integrated
// numerically over the spindle angle (1440 angles) and the cutting edge (500 elements on the
// corner, 500 on the flank, 200 on a bull's end face), the local edge frame of Lee & Altintas
// (1996) on the tilted tool: at tooth angle alpha (clockwise tool: alpha = -(theta + 2 pi j / N -
// tan(beta) h / R), h the height above the tip along the axis: a constant-lead helix), the radial
// direction u = cos(alpha) e1 + sin(alpha) e2 of any frame e1, e2 normal to w (the mean over a
// revolution does not depend on its phase), the edge's outward normal n = sin(kappa) u -
// cos(kappa) w, the cutting velocity's direction t = -(w x u), b = cos(kappa) u + sin(kappa) w.
// Chip: Lee & Altintas' h = f sin(phi) sin(kappa) generalized to any axis, the feed per tooth
// projected on the normal, f (x . n), where positive (the front of the tool, facing the uncut
// material of a steady straight cut) and the point below the top face. Force (the project's
// convention, Lee & Altintas' with +Fa towards the spindle): -Ft t - Fr n + Fa b, Ft = Ktc h db +
// Kte db (Fr, Fa alike).
Vector3d reference_mean(const TiltedSlot& s, const mil::CuttingLaw& law) {
  struct Edge {
    double h, r, kappa, db;
  };
  std::vector<Edge> edge;
  const double a = s.R - s.rc;  // the corner's circle of centres (0 for a ball)
  const int n_end = 200, n_corner = 500, n_flank = 500;
  for (int i = 0; i < n_end && a > 0; ++i) edge.push_back({0, (i + 0.5) * a / n_end, 0, a / n_end});
  for (int i = 0; i < n_corner; ++i) {
    const double k = (i + 0.5) * M_PI / 2 / n_corner;
    edge.push_back({s.rc * (1 - std::cos(k)), a + s.rc * std::sin(k), k, s.rc * M_PI / 2 / n_corner});
  }
  for (int i = 0; i < n_flank; ++i) {
    const double dh = (s.flute - s.rc) / n_flank;
    edge.push_back({s.rc + (i + 0.5) * dh, s.R, M_PI / 2, dh});
  }
  // a frame normal to w: z turned onto w by the smallest rotation (Rodrigues)
  const Eigen::Matrix3d turn = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), s.w).toRotationMatrix();
  const Vector3d e1 = turn * Vector3d::UnitX(), e2 = turn * Vector3d::UnitY(), w = s.w;
  const Vector3d tip(0, 0, s.tip_z());
  const int angles = 1440;
  Vector3d F = Vector3d::Zero();
  for (int an = 0; an < angles; ++an) {
    const double theta = (an + 0.5) * 2 * M_PI / angles;
    for (int j = 0; j < s.teeth; ++j)
      for (const Edge& e : edge) {
        const double alpha = -(theta + 2 * M_PI * j / s.teeth - std::tan(s.helix) * e.h / s.R);
        const Vector3d u = std::cos(alpha) * e1 + std::sin(alpha) * e2;
        if ((tip + e.h * w + e.r * u).z() >= 0) continue;  // above the top face
        const Vector3d n = std::sin(e.kappa) * u - std::cos(e.kappa) * w;
        const double chip = s.fz * n.x();
        if (!(chip > 0)) continue;  // the back of the tool: the surface it left
        const Vector3d t = -w.cross(u), b = std::cos(e.kappa) * u + std::sin(e.kappa) * w;
        const double Ft = law.Ktc * chip * e.db + law.Kte * e.db, Fr = law.Krc * chip * e.db + law.Kre * e.db,
                     Fa = law.Kac * chip * e.db + law.Kae * e.db;
        F += -Ft * t - Fr * n + Fa * b;
      }
  }
  return F / angles;
}

// The axis of a lead (towards the feed +x) and a tilt (towards its left, +y), by hand.
Vector3d lead_tilt(double lead_deg, double tilt_deg) {
  const double l = lead_deg * M_PI / 180, t = tilt_deg * M_PI / 180;
  return Vector3d(std::sin(l) * std::cos(t), std::sin(t), std::cos(l) * std::cos(t));
}

// Within rel of the reference's magnitude (the difference vector); both printed.
void check_against_reference(const char* what, const Vector3d& got, const Vector3d& want, double rel) {
  const double d = (got - want).norm() / want.norm();
  std::printf("%s: dexel (%.2f, %.2f, %.2f) N, reference (%.2f, %.2f, %.2f) N, difference %.2f %% of its magnitude\n",
              what, got.x(), got.y(), got.z(), want.x(), want.y(), want.z(), 100 * d);
  INFO(what << ": dexel (" << got.transpose() << ") N, reference (" << want.transpose() << ") N");
  CHECK(d <= rel);
}
}  // namespace

// Tolerance of both cases: 3 % of the force's magnitude, as for the untilted ball and bull nose
// (dexel_cut_test.cpp: 0.6 to 1.9 %). What the stock's model adds to the law, and the
// reference has not: the chip read along grid lines at 0.1 mm cells and interpolated over four
// of them (a chip of 50 um is half a cell), the elements the top face crosses (within a cell of a
// 2 mm deep cut: their edge force and chip phase in over it) and the teeth's sweeps in 2 deg
// sub-steps with the pose interpolated.

TEST_CASE("a tilted ball end mill's mean forces on the dexel stock equal the integrated Lee-Altintas model",
          "[stock][dexel_cut][tilted]") {
  // 10 mm ball, 2 teeth, 30 deg helix, 15 deg lead and 15 deg tilt, the lowest point 2 mm deep
  // (the hemisphere only: its rim stays above the top face), 0.05 mm per tooth.
  TiltedSlot s;
  s.w = lead_tilt(15, 15);
  check_against_reference("ball, 15 deg lead, 15 deg tilt, 2 mm deep", dexel_mean(s, al7075()), reference_mean(s, al7075()),
                          0.03);
}

TEST_CASE("a tilted bull-nose end mill's mean forces on the dexel stock equal the integrated model",
          "[stock][dexel_cut][tilted]") {
  // 10 mm bull nose r_c = 1.5 mm, 3 teeth, 30 deg helix, 10 deg lead, the lowest point 2 mm deep
  // (the torus, and the flank at the front from 0.76 mm deep; the end face trails: its chip f x . (-w) < 0).
  TiltedSlot s;
  s.shape = EndShape::bull, s.rc = 0.0015, s.teeth = 3;
  s.w = lead_tilt(10, 0);
  check_against_reference("bull r_c = 1.5 mm, 10 deg lead, 2 mm deep", dexel_mean(s, al7075()), reference_mean(s, al7075()),
                          0.03);
}

TEST_CASE("the tilted reference on a vertical axis is Lee and Altintas' matrix form", "[stock][dexel_cut][tilted]") {
  // Reference: the untilted ball slot's mean force integrated in Lee & Altintas' matrix form with
  // the chip f sin(phi) sin(kappa) (tests/runtime/stock/dexel_cut_test.cpp, docs/stock.md: 10 mm
  // ball, 2 straight teeth, 2 mm deep, 0.05 mm per tooth: (-30.43, 121.47, 143.23) N), within
  // 0.05 N a component (its printed rounding and its 400 elements against these 500): the
  // vector form above with w = z reproduces it, so the tilted cases test the stock, not the frame.
  TiltedSlot s;
  s.helix = 0;
  const Vector3d ref = reference_mean(s, al7075());
  std::printf("vertical ball slot 2 mm, straight teeth: reference (%.2f, %.2f, %.2f) N\n", ref.x(), ref.y(), ref.z());
  CHECK(ref.x() == Approx(-30.43).margin(0.05));
  CHECK(ref.y() == Approx(121.47).margin(0.05));
  CHECK(ref.z() == Approx(143.23).margin(0.05));
}
