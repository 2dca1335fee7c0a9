#include "stock/dexel.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "core/error.hpp"

using namespace robomill::stock;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {
// 30 x 30 x 10 mm block, top face z = 0
std::vector<Vector2d> block() { return {Vector2d(0, -0.03), Vector2d(0.03, -0.03), Vector2d(0.03, 0), Vector2d(0, 0)}; }
const double R = 0.005;  // tool radius
EndMill tool(EndShape s, double rc = 0) { return make_end_mill(s, R, rc, 0.02); }
ToolPose at(const Vector3d& tip, const Vector3d& axis = Vector3d::UnitZ()) { return {tip, axis.normalized()}; }

// The tool along the polyline of tips (vertical axis).
void mill(DexelStock& s, const EndMill& t, const std::vector<Vector3d>& tips) {
  s.remove(t, at(tips[0]));
  for (size_t i = 1; i < tips.size(); ++i) s.remove_move(t, at(tips[i - 1]), at(tips[i]));
}
std::vector<Vector3d> helix(const Vector2d& c, double radius, double pitch, double turns, double z0) {
  std::vector<Vector3d> p;
  const int n = int(turns * 1800);  // 0.2 deg chords: 8 nm sag at 8 mm
  for (int i = 0; i <= n; ++i) {
    const double a = 2 * M_PI * turns * i / n;
    p.emplace_back(c.x() + radius * std::cos(a), c.y() + radius * std::sin(a), z0 - pitch * turns * i / n);
  }
  return p;
}
double rel(double a, double b) { return std::abs(a - b) / b; }

// Reference for the helix: a point at radius r from the helix axis is covered by the tool centre
// within the angle alpha(r) either side of it (law of cosines); the depth there is the helix's at
// the last covering angle, which over the point's angle averages 2 pi d - p pi + 2 p alpha -
// p alpha^2 / pi (by hand, integrating the sawtooth); the volume is its integral over r, by
// Simpson's rule on 20000 intervals.
double helix_volume(double Rc, double pitch, double depth) {
  auto f = [&](double r) {
    double alpha = M_PI;
    if (r > R - Rc) alpha = std::acos(std::clamp((Rc * Rc + r * r - R * R) / (2 * Rc * r), -1.0, 1.0));
    return r * (2 * M_PI * depth - pitch * M_PI + 2 * pitch * alpha - pitch * alpha * alpha / M_PI);
  };
  const double a = std::max(0.0, Rc - R), b = Rc + R;
  const int n = 20000;
  double s = f(a) + f(b);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4 : 2) * f(a + (b - a) * i / n);
  return s * (b - a) / n / 3;
}

TEST_CASE("a dexel block holds its volume on all three grids", "[stock][dexel]") {
  DexelStock s(block(), -0.01, 0, 1e-4);
  for (int k = 0; k < 3; ++k) CHECK(s.volume(k) == Approx(0.03 * 0.03 * 0.01).epsilon(1e-12));  // reference: a box
  // an L-shaped prism (either orientation): area 0.03^2 - 0.015^2 by hand
  std::vector<Vector2d> L = {Vector2d(0, 0), Vector2d(0, 0.03), Vector2d(0.015, 0.03), Vector2d(0.015, 0.015),
                             Vector2d(0.03, 0.015), Vector2d(0.03, 0)};
  DexelStock l(L, 0, 0.005, 1e-4);
  for (int k = 0; k < 3; ++k) CHECK(l.volume(k) == Approx((0.03 * 0.03 - 0.015 * 0.015) * 0.005).epsilon(1e-9));
  CHECK_THROWS_AS(DexelStock(block(), 0, -0.01, 1e-4), robomill::UserError);
  CHECK_THROWS_AS(DexelStock(block(), -0.01, 0, 0), robomill::UserError);
  CHECK_THROWS_AS(DexelStock(block(), -0.01, 0, 1e-7), robomill::UserError);  // 1e11 lines
}

TEST_CASE("subtracting an interval trims, splits and drops segments", "[stock][dexel]") {
  std::vector<Segment> s = {{0, 1}, {2, 3}};
  CHECK(subtract_interval(s, 0.5, 2.5, 1e-9));
  REQUIRE(s.size() == 2);
  CHECK(s[0].hi == 0.5);
  CHECK(s[1].lo == 2.5);
  CHECK(subtract_interval(s, 2.6, 2.7, 1e-9));
  REQUIRE(s.size() == 3);
  CHECK_FALSE(subtract_interval(s, 0.5 - 1e-10, 0.6, 1e-9));  // a graze leaves it
  CHECK(subtract_interval(s, -1, 5, 1e-9));
  CHECK(s.empty());
}

void check_volumes(int which) {
  // Default resolution: a hundredth of the tool diameter. References by hand: a straight slot
  // (flat end mill, depth d, length L) removes 2 R d L + pi R^2 d; a full circle of radius Rc > R
  // removes the annulus 4 pi Rc R d; a ramp from the top face down to d over a horizontal length
  // L removes d (R L + pi R^2) (each point keeps the depth of the last tool position over it);
  // a helix: helix_volume above.
  const EndMill flat = tool(EndShape::flat);
  struct Job {
    const char* name;
    std::vector<Vector3d> path;
    double volume;
  };
  const Vector3d a(0.0053, -0.0061, -0.0023), b(0.0242, -0.0197, -0.0023);
  const double L = (b - a).head<2>().norm();
  const Vector3d ra(0.0052, -0.0059, 0), rb(0.0224, -0.0213, -0.0021);
  const double Lr = (rb - ra).head<2>().norm();
  std::vector<Job> jobs = {
      {"slot", {a, b}, 2 * R * 0.0023 * L + M_PI * R * R * 0.0023},
      {"circle", helix(Vector2d(0.0151, -0.0146), 0.0073, 0, 1, -0.0017), 4 * M_PI * 0.0073 * R * 0.0017},
      {"ramp", {ra, rb}, 0.0021 * (R * Lr + M_PI * R * R)},
      {"helix", helix(Vector2d(0.0152, -0.0149), 0.0031, 0.001, 2, 0), helix_volume(0.0031, 0.001, 0.002)},
  };
  {
    const Job& job = jobs[size_t(which)];
    INFO(job.name);
    double err[3];
    const double res[3] = {2e-4, 1e-4, 5e-5};
    for (int r = 0; r < 3; ++r) {
      DexelStock s(block(), -0.004, 0, res[r]);
      mill(s, flat, job.path);
      err[r] = rel(s.removed_volume(), job.volume);
      // the x and y lines agree with the z lines to the resolution: they sample the depth d at
      // cell centres, so within a cell of d (and the lines' ends are exact)
      const double depth = -job.path.back().z();
      CHECK(rel(s.initial_volume() - s.volume(0), job.volume) < s.cell().z() / depth + 0.01);
      CHECK(rel(s.initial_volume() - s.volume(1), job.volume) < s.cell().z() / depth + 0.01);
      std::printf("%s at %.3g mm: removed %.6g mm^3, closed form %.6g mm^3, error %.3g %%\n", job.name,
                  res[r] * 1e3, s.removed_volume() * 1e9, job.volume * 1e9, err[r] * 100);
    }
    CHECK(err[1] < 0.005);  // the default resolution
    CHECK(err[2] < 0.005);
    CHECK(err[2] < err[0] + 1e-4);  // converging with the resolution
  }
}
}  // namespace

TEST_CASE("a straight slot's removed volume matches its closed form", "[stock][dexel]") { check_volumes(0); }
TEST_CASE("a full circle's removed volume matches its closed form", "[stock][dexel]") { check_volumes(1); }
TEST_CASE("a ramp's removed volume matches its closed form", "[stock][dexel]") { check_volumes(2); }
TEST_CASE("a helix's removed volume matches its closed form", "[stock][dexel]") { check_volumes(3); }

TEST_CASE("ball and bull-nose slots remove their cross-section times the length plus the tool's end", "[stock][dexel]") {
  // References by hand: a ball of radius R at depth d cuts the circular segment
  // R^2 acos((R - d) / R) - (R - d) sqrt(2 R d - d^2) and its ends a spherical cap
  // pi d^2 (3 R - d) / 3; a bull nose (corner rc <= d) the rounded rectangle 2 R d - (2 - pi/2) rc^2
  // and its ends the solid of revolution pi (R^2 (d - rc) + a^2 rc + pi a rc^2 / 2 + 2 rc^3 / 3),
  // a = R - rc.
  const Vector3d a(0.0053, -0.0061, -0.0023), b(0.0242, -0.0197, -0.0023);
  const double L = (b - a).head<2>().norm(), d = 0.0023;
  const double ball = (R * R * std::acos((R - d) / R) - (R - d) * std::sqrt(2 * R * d - d * d)) * L +
                      M_PI * d * d * (3 * R - d) / 3;
  const double rc = 0.0015, ar = R - rc;
  const double bull = (2 * R * d - (2 - M_PI / 2) * rc * rc) * L +
                      M_PI * (R * R * (d - rc) + ar * ar * rc + M_PI * ar * rc * rc / 2 + 2 * rc * rc * rc / 3);
  DexelStock s1(block(), -0.004, 0, 1e-4), s2(block(), -0.004, 0, 1e-4);
  mill(s1, tool(EndShape::ball), {a, b});
  mill(s2, tool(EndShape::bull, rc), {a, b});
  std::printf("ball slot: %.6g vs %.6g mm^3; bull slot: %.6g vs %.6g mm^3\n", s1.removed_volume() * 1e9,
              ball * 1e9, s2.removed_volume() * 1e9, bull * 1e9);
  CHECK(rel(s1.removed_volume(), ball) < 0.005);
  CHECK(rel(s2.removed_volume(), bull) < 0.005);
}

TEST_CASE("a ball-end raster leaves the closed-form scallop height", "[stock][dexel]") {
  // Reference: passes s apart with a ball of radius R leave cusps h = R - sqrt(R^2 - (s/2)^2)
  // above the passes' bottom. Measured on the height map (the z lines at cell centres) in the
  // middle of the passes: within 10 % at the default resolution (s = 3 mm) and at half of it
  // (s = 1.5 mm, h = 57 um).
  for (auto [s, res] : {std::pair{0.003, 1e-4}, std::pair{0.0015, 5e-5}}) {
    DexelStock st(block(), -0.003, 0, res);
    const double z = -0.001, y0 = -0.00627;
    const int passes = 5;
    for (int i = 0; i < passes; ++i) mill(st, tool(EndShape::ball), {Vector3d(0.011, y0 - i * s, z), Vector3d(0.019, y0 - i * s, z)});
    const double h = R - std::sqrt(R * R - s * s / 4);
    const int ix = int((0.015 - st.lower().x()) / st.cell().x());
    for (int i = 0; i + 1 < passes; ++i) {
      double top = -1;
      for (int iy = 0; iy < st.cells(1); ++iy) {
        const double y = st.centre(1, iy);
        if (y < y0 - i * s && y > y0 - (i + 1) * s) top = std::max(top, st.height(ix, iy));
      }
      INFO("s = " << s << " pass " << i << ": scallop " << (top - z) * 1e6 << " um, closed form " << h * 1e6 << " um");
      CHECK(rel(top - z, h) < 0.10);
    }
  }
}

TEST_CASE("a flat end mill with a lead angle cuts a slot whose floor is an ellipse arc", "[stock][dexel]") {
  // Reference: the end face (radius R) tilted by beta about the slot's normal projects along the
  // feed onto an ellipse of half-axes R (across) and R sin(beta) (down): the floor at y from the
  // slot's centre is the tip's depth minus R sin(beta) sqrt(1 - y^2 / R^2). To one cell.
  for (double beta_deg : {10.0, 20.0, 45.0}) {
    const double beta = beta_deg * M_PI / 180;
    DexelStock st(block(), -0.006, 0, 1e-4);
    const Vector3d axis(std::sin(beta), 0, std::cos(beta));
    const double yc = -0.01503, zt = -0.0015;
    const EndMill t = tool(EndShape::flat);
    st.remove(t, at(Vector3d(0.005, yc, zt), axis));
    st.remove_move(t, at(Vector3d(0.005, yc, zt), axis), at(Vector3d(0.025, yc, zt), axis));
    const int ix = int((0.015 - st.lower().x()) / st.cell().x());
    double worst = 0;
    for (int iy = 0; iy < st.cells(1); ++iy) {
      const double y = st.centre(1, iy) - yc;
      if (std::abs(y) > 0.98 * R) continue;
      const double floor = zt - R * std::sin(beta) * std::sqrt(1 - y * y / (R * R));
      worst = std::max(worst, std::abs(st.height(ix, iy) - floor));
    }
    INFO(beta_deg << " deg: largest floor error " << worst * 1e6 << " um");
    CHECK(worst < st.cell().z());
  }
}
