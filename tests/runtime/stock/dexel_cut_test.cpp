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
  CHECK_THROWS_AS(make_dexel_cutter(make_end_mill(EndShape::ball, 0.005, 0, 0.02), pocket_tool(0), false),
                  robomill::UserError);
  auto g = pocket_tool(0);
  g.runout_offset = 1e-5;
  CHECK_THROWS_AS(make_dexel_cutter(make_end_mill(EndShape::flat, 0.005, 0, 0.02), g), robomill::UserError);
}

namespace {
// A rigid straight cut on the dexel stock at any pose: the tip moves along +x at f per tooth
// (the axis fixed), the stock first cleared by the tool's whole solid up to the start (so that
// two revolutions settle the chips), then `revolutions` averaged; 40 steps a revolution.
struct RigidCut {
  EndMill shape;
  mil::ToolGeometry geometry;
  Vector3d axis = Vector3d::UnitZ();
  double tip_z = 0, y = -0.01, fz = 0.05e-3, fa = 0;  // fa: axial feed per tooth (down), m
  double x_start = 0.012;
  int revolutions = 4;
};
struct CutResult {
  Vector3d mean = Vector3d::Zero();
  double peak_chip = 0;
  bool centre_needed = false;  // at any averaged step
};
CutResult rigid_cut(const RigidCut& c, const mil::CuttingLaw& law, double x_approach) {
  const std::vector<Vector2d> box = {Vector2d(0, -0.02), Vector2d(0.04, -0.02), Vector2d(0.04, 0), Vector2d(0, 0)};
  DexelStock stock(box, -0.006, 0, 1e-4);
  const DexelCutter cutter = make_dexel_cutter(c.shape, c.geometry);
  const int teeth = c.geometry.teeth, spr = 40, warm = 2;
  const double dtheta = 2 * M_PI / spr, dx = c.fz * teeth / spr, dz = c.fa * teeth / spr;
  ToolPose p0, p;
  p0.axis = p.axis = c.axis;
  p0.tip = Vector3d(x_approach, c.y, c.tip_z);
  p.tip = Vector3d(c.x_start, c.y, c.tip_z);
  if (x_approach != c.x_start) stock.remove_move(c.shape, p0, p);
  DexelChips chips;
  CutResult out;
  double th_prev = 0;
  ToolPose prev = p;
  const int total = (warm + c.revolutions) * spr;
  for (int i = 1; i <= total; ++i) {
    const double th = i * dtheta + 0.5 * dtheta;  // half a step off the teeth's entry and exit
    p.tip = Vector3d(c.x_start + i * dx, c.y, c.tip_z - i * dz);
    const Vector3d F = dexel_cutting_force(stock, cutter, law, th, p, chips);
    if (i > warm * spr) {
      out.mean += F / (c.revolutions * spr);
      out.peak_chip = std::max(out.peak_chip, chips.chip.maxCoeff());
      out.centre_needed = out.centre_needed || needs_centre_cutting(stock, cutter, p);
    }
    remove_swept_by_teeth(stock, cutter, i == 1 ? th - dtheta : th_prev, prev, th, p);
    th_prev = th, prev = p;
  }
  return out;
}

// REFERENCE (independent of the stock): the mean force of a rigid, steady straight cut along +x,
// integrated numerically over the spindle angle and the cutting edge with the analytic chip of
// Lee & Altintas (1996), h = f_t sin(phi) sin(kappa) for the feed f_t along +x (phi clockwise from
// +y, Altintas' convention), the same force law (Ft = Ktc h db + Kte db, Fr, Fa alike) and the
// local edge frame written in Lee & Altintas' matrix form (their axial force with this project's
// sign: +Fa along the edge towards the spindle). `edge(kappa_index)` gives the edge: height above
// the tip, kappa, db; `in_cut(height)` whether the edge point is below the top face.
struct EdgePoint {
  double h, kappa, db;
};
Vector3d reference_mean(const std::vector<EdgePoint>& edge, double depth, double R, int teeth, double helix, double ft,
                        const mil::CuttingLaw& law, int angles = 1440) {
  Vector3d F = Vector3d::Zero();
  for (int a = 0; a < angles; ++a) {
    const double theta = (a + 0.5) * 2 * M_PI / angles;
    for (int j = 0; j < teeth; ++j)
      for (const EdgePoint& e : edge) {
        if (e.h > depth) continue;
        // clockwise tool: phi grows with theta; the helix lags the edge behind its tip
        const double phi = std::fmod(theta + 2 * M_PI * j / teeth - std::tan(helix) * e.h / R + 8 * M_PI, 2 * M_PI) + 0.0;
        if (!(phi > 0 && phi < M_PI)) continue;  // a slot: from phi = 0 to pi
        const double sp = std::sin(phi), cp = std::cos(phi), sk = std::sin(e.kappa), ck = std::cos(e.kappa);
        const double h = ft * sp * sk;
        const double Ft = law.Ktc * h * e.db + law.Kte * e.db, Fr = law.Krc * h * e.db + law.Kre * e.db,
                     Fa = law.Kac * h * e.db + law.Kae * e.db;
        F.x() += -Ft * cp - Fr * sk * sp + Fa * ck * sp;
        F.y() += Ft * sp - Fr * sk * cp + Fa * ck * cp;
        F.z() += Fr * ck + Fa * sk;
      }
  }
  return F / angles;
}
std::vector<EdgePoint> corner_edge(double a, double rc, double R, double depth, int n) {
  // torus (a > 0) or hemisphere (a = 0) of radius rc, then the flank up to depth
  std::vector<EdgePoint> out;
  for (int i = 0; i < n; ++i) {
    const double k = (i + 0.5) * M_PI / 2 / n;
    out.push_back({rc * (1 - std::cos(k)), k, rc * M_PI / 2 / n});
  }
  (void)a;
  for (int i = 0; i < n && depth > rc; ++i) out.push_back({rc + (i + 0.5) * (depth - rc) / n, M_PI / 2, (depth - rc) / n});
  return out;
}
void check_reference(const Vector3d& got, const Vector3d& want, double rel) {
  std::printf("  difference %.2f %% of the reference's magnitude\n", 100 * (got - want).norm() / want.norm());
  INFO("dexel (" << got.transpose() << ") N, reference (" << want.transpose() << ") N");
  CHECK((got - want).norm() <= rel * want.norm());
}
}  // namespace

TEST_CASE("a ball end mill's mean forces on the dexel stock equal the integrated Lee-Altintas model", "[stock][dexel_cut]") {
  // Reference: reference_mean above (numerical integration of the same force law over the ball
  // edge with the analytic chip f sin(phi) sin(kappa)). 10 mm ball, 2 teeth, a slot 2 mm deep
  // (below R: the hemisphere only), 0.05 mm per tooth, the book's Al 7075 law.
  const mil::CuttingLaw law = al7075();
  for (double helix : {0.0, M_PI / 6}) {
    RigidCut c;
    c.shape = make_end_mill(EndShape::ball, 0.005, 0, 0.008);
    c.geometry = pocket_tool(helix);
    c.geometry.teeth = 2;
    c.tip_z = -0.002;
    const CutResult d = rigid_cut(c, law, -0.006);
    const Vector3d ref = reference_mean(corner_edge(0, 0.005, 0.005, 0.002, 400), 0.002, 0.005, 2, helix, c.fz, law);
    std::printf("ball slot 2 mm, helix %.0f deg: dexel (%.2f, %.2f, %.2f) N, reference (%.2f, %.2f, %.2f) N, peak chip %.2f um\n",
                helix * 180 / M_PI, d.mean.x(), d.mean.y(), d.mean.z(), ref.x(), ref.y(), ref.z(), d.peak_chip * 1e6);
    check_reference(d.mean, ref, 0.03);
    CHECK(d.centre_needed);  // a ball's tip cuts (f^2 / 2R a tooth): centre cutting
  }
}

TEST_CASE("a bull-nose end mill's mean forces on the dexel stock equal the integrated model", "[stock][dexel_cut]") {
  // Reference: reference_mean over the torus (r_c = 1.5 mm, kappa 0 to 90 deg) and the flank up to
  // the 2 mm depth; the end face's chip f sin(0) is zero. 10 mm bull nose, 3 teeth, 30 deg helix.
  const mil::CuttingLaw law = al7075();
  RigidCut c;
  c.shape = make_end_mill(EndShape::bull, 0.005, 0.0015, 0.008);
  c.geometry = pocket_tool(M_PI / 6);
  c.tip_z = -0.002;
  const CutResult d = rigid_cut(c, law, -0.006);
  const Vector3d ref = reference_mean(corner_edge(0.0035, 0.0015, 0.005, 0.002, 400), 0.002, 0.005, 3, M_PI / 6, c.fz, law);
  std::printf("bull slot 2 mm: dexel (%.2f, %.2f, %.2f) N, reference (%.2f, %.2f, %.2f) N, peak chip %.2f um\n", d.mean.x(),
              d.mean.y(), d.mean.z(), ref.x(), ref.y(), ref.z(), d.peak_chip * 1e6);
  check_reference(d.mean, ref, 0.03);
  CHECK(d.peak_chip == Approx(0.05e-3).epsilon(0.05));
  CHECK_FALSE(d.centre_needed);  // the end face trails: no material at the centre
}

TEST_CASE("a tilted flat end mill's mean forces on the dexel stock equal the integration on the tilted tool", "[stock][dexel_cut]") {
  // Reference (independent of the stock): the vertical flat end mill's flank law in the tool's own
  // frame (Altintas: -Ft along the cutting velocity, -Fr radial, +Fa along the axis), the chip
  // f_t (x . u) of the feed on the tool's radial direction u, each element in the cut when it is
  // in front (chip > 0) and below the top face, rotated to the stock by the lead rotation about y;
  // the end face trails (its chip f_t x . (-w) < 0). 15 deg lead, the lowest point 1 mm deep.
  const mil::CuttingLaw law = al7075();
  const double R = 0.005, lead = 15 * M_PI / 180, helix = M_PI / 6, depth = 0.001, L = 0.006;
  RigidCut c;
  c.shape = make_end_mill(EndShape::flat, R, 0, L);
  c.geometry = pocket_tool(helix);
  c.axis = Vector3d(std::sin(lead), 0, std::cos(lead));
  c.tip_z = -depth + R * std::sin(lead);
  const CutResult d = rigid_cut(c, law, -0.006);
  const Eigen::Matrix3d Ry = Eigen::AngleAxisd(lead, Vector3d::UnitY()).toRotationMatrix();
  Vector3d ref = Vector3d::Zero();
  const int angles = 720, heights = 600;
  for (int a = 0; a < angles; ++a) {
    const double theta = (a + 0.5) * 2 * M_PI / angles;
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < heights; ++i) {
        const double dz = L / heights, h = (i + 0.5) * dz;
        const double alpha = -(theta + 2 * M_PI * j / 3 - std::tan(helix) * h / R);  // clockwise tool
        const Vector3d u(std::cos(alpha), std::sin(alpha), 0), tv(std::sin(alpha), -std::cos(alpha), 0);
        const Vector3d point = Ry * (Vector3d(0, 0, h) + R * u);
        if (c.tip_z + point.z() > 0) continue;
        const double chip = c.fz * (Ry * u).x();
        if (!(chip > 0)) continue;
        const double Ft = law.Ktc * chip * dz + law.Kte * dz, Fr = law.Krc * chip * dz + law.Kre * dz,
                     Fa = law.Kac * chip * dz + law.Kae * dz;
        ref += Ry * (-Ft * tv - Fr * u + Fa * Vector3d::UnitZ());
      }
  }
  ref /= angles;
  std::printf("flat, 15 deg lead, 1 mm deep slot: dexel (%.2f, %.2f, %.2f) N, reference (%.2f, %.2f, %.2f) N, peak chip %.2f um\n", d.mean.x(),
              d.mean.y(), d.mean.z(), ref.x(), ref.y(), ref.z(), d.peak_chip * 1e6);
  check_reference(d.mean, ref, 0.03);
  CHECK_FALSE(d.centre_needed);
}

TEST_CASE("a plunge's axial force on the dexel stock is the end edge's closed form", "[stock][dexel_cut]") {
  // Reference: the end-edge model's closed form. Each of the N teeth's end edges, from the centre
  // to the radius R, cuts the axial feed per tooth f_a over its whole length, its normal -w: the
  // thrust is N R (Krc f_a + Kre) (the tangential and the radial Fa cancel over the teeth). A
  // 10 mm flat, 3 teeth, 0.02 mm per tooth down.
  const mil::CuttingLaw law = al7075();
  RigidCut c;
  c.shape = make_end_mill(EndShape::flat, 0.005, 0, 0.008);
  c.geometry = pocket_tool(M_PI / 6);
  // from 0.03 mm above the top face: in the cut after half a revolution (0.06 mm a revolution)
  c.fz = 0, c.fa = 0.02e-3, c.tip_z = 0.03e-3, c.x_start = 0.02, c.revolutions = 4;
  const CutResult d = rigid_cut(c, law, c.x_start);
  const double closed = 3 * 0.005 * (law.Krc * c.fa + law.Kre);
  std::printf("plunge 0.02 mm a tooth: Fz %.2f N (closed form %.2f), Fx %.3f, Fy %.3f N, peak chip %.2f um\n", d.mean.z(),
              closed, d.mean.x(), d.mean.y(), d.peak_chip * 1e6);
  CHECK(d.mean.z() == Approx(closed).epsilon(0.01));
  CHECK(std::hypot(d.mean.x(), d.mean.y()) < 0.01 * closed);
  CHECK(d.centre_needed);
}

TEST_CASE("the tool frame and the lead and tilt axis", "[stock][dexel_cut]") {
  // Reference: the definitions by hand. The frame is right-handed and orthonormal, e1 = x on the
  // vertical axis and +x turned about y for an axis leaning in x; lead turns the axis towards the
  // feed, tilt towards its left (z x f).
  Vector3d e1, e2;
  tool_frame(Vector3d::UnitZ(), e1, e2);
  CHECK((e1 - Vector3d::UnitX()).norm() < 1e-15);
  CHECK((e2 - Vector3d::UnitY()).norm() < 1e-15);
  const double a = 0.4;
  const Vector3d w(std::sin(a), 0, std::cos(a));
  tool_frame(w, e1, e2);
  CHECK((e1 - Vector3d(std::cos(a), 0, -std::sin(a))).norm() < 1e-12);
  CHECK((e2 - Vector3d::UnitY()).norm() < 1e-12);
  for (const Vector3d& v : {Vector3d(0.3, -0.5, 0.8), Vector3d(-0.9, 0.1, 0.2)}) {
    tool_frame(v.normalized(), e1, e2);
    CHECK(std::abs(e1.dot(v.normalized())) < 1e-12);
    CHECK(std::abs(e1.norm() - 1) < 1e-12);
    CHECK((e1.cross(e2) - v.normalized()).norm() < 1e-12);
  }
  const Vector2d feed(0, 2);  // along +y
  CHECK((lead_tilt_axis(feed, a, 0) - Vector3d(0, std::sin(a), std::cos(a))).norm() < 1e-12);
  CHECK((lead_tilt_axis(feed, 0, a) - Vector3d(-std::sin(a), 0, std::cos(a))).norm() < 1e-12);
  CHECK(std::abs(lead_tilt_axis(feed, 0.3, -0.2).norm() - 1) < 1e-12);
}

TEST_CASE("a ramp's axial force on the dexel stock is the end edge's and the flank's closed form", "[stock][dexel_cut]") {
  // Reference: closed forms of the two edges' thrust. A 10 mm flat end mill (3 teeth, 30 deg)
  // ramps at 3 deg along +x from the end of a 1 mm deep slot: the end edge cuts the axial feed per
  // tooth f_a = f tan 3 deg over its whole length (N R (Krc f_a + Kre), as in a plunge); the flank
  // cuts the slot's chip f sin(phi) over the tip's depth d, whose mean axial force is
  // N d (2 Kac f + pi Kae) / (2 pi) (Altintas' slot integral of Fa), d the mean depth averaged.
  const mil::CuttingLaw law = al7075();
  RigidCut c;
  c.shape = make_end_mill(EndShape::flat, 0.005, 0, 0.008);
  c.geometry = pocket_tool(M_PI / 6);
  c.tip_z = -0.001;
  c.fa = c.fz * std::tan(3 * M_PI / 180);
  const CutResult d = rigid_cut(c, law, -0.006);
  const int N = 3;
  // the averaged steps: revolutions 3 to 6 (steps 81 to 240), the tip 1 mm + f_a N per revolution deeper
  const double mean_depth = 0.001 + c.fa * N * (80.5 + 240.5) / 2 / 40;
  const double end = N * 0.005 * (law.Krc * c.fa + law.Kre);
  const double flank = N * mean_depth * (2 * law.Kac * c.fz + M_PI * law.Kae) / (2 * M_PI);
  std::printf("ramp 3 deg from 1 mm: Fz %.2f N (closed form %.2f: end edge %.2f, flank %.2f)\n", d.mean.z(), end + flank,
              end, flank);
  CHECK(d.mean.z() == Approx(end + flank).epsilon(0.01));
  CHECK(d.centre_needed);
}
