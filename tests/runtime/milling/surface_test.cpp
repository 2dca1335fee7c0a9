#include "milling/surface.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "milling/forces.hpp"

using namespace robomill::milling;
using Eigen::Vector2d;

namespace {
std::vector<Vector2d> square(double x0, double y0, double x1, double y1) {
  return {Vector2d(x0, y0), Vector2d(x1, y0), Vector2d(x1, y1), Vector2d(x0, y1)};
}
bool in_convex(const std::vector<Vector2d>& E, const Vector2d& p) {
  for (size_t k = 0; k < E.size(); ++k) {
    Vector2d e = E[(k + 1) % E.size()] - E[k], w = p - E[k];
    if (e.x() * w.y() - e.y() * w.x() <= 0) return false;
  }
  return true;
}
}  // namespace

TEST_CASE("the paper's rectangle has its upper-left corner at the origin", "[milling][surface]") {
  Surface s(Surface::rectangle(0.05, 0.02), 2, 0.002);
  CHECK(s.area(0) == Approx(0.05 * 0.02));  // reference: width x height
  CHECK(s.area(1) == Approx(0.05 * 0.02));
  CHECK(s.contains(0, Vector2d(0.01, -0.01)));
  CHECK_FALSE(s.contains(0, Vector2d(0.01, 0.001)));
  CHECK_FALSE(s.contains(0, Vector2d(-0.001, -0.01)));
}

TEST_CASE("erasing squares removes exactly their overlap with the workpiece", "[milling][surface]") {
  // Reference: areas of axis-aligned rectangles, by hand.
  Surface s(Surface::rectangle(0.05, 0.02), 1, 0.003);
  EraseWorkspace ws;
  REQUIRE(s.erase(0, square(0.01, -0.005, 0.02, 0.005), ws));  // notch in the top edge
  CHECK(s.area(0) == Approx(0.001 - 0.01 * 0.005));
  CHECK(s.chains(0).size() == 1);
  REQUIRE(s.erase(0, square(0.03, -0.015, 0.035, -0.01), ws));  // a hole inside the material
  CHECK(s.area(0) == Approx(0.001 - 0.01 * 0.005 - 0.005 * 0.005));
  CHECK(s.chains(0).size() == 2);
  CHECK_FALSE(s.contains(0, Vector2d(0.032, -0.012)));
  REQUIRE(s.erase(0, square(0.029, -0.016, 0.036, -0.009), ws));  // grows the hole
  CHECK(s.area(0) == Approx(0.001 - 0.01 * 0.005 - 0.007 * 0.007));
  REQUIRE(s.erase(0, square(0.04, -0.03, 0.045, 0.01), ws));  // cuts the workpiece in two
  CHECK(s.chains(0).size() == 3);
  CHECK(s.area(0) == Approx(0.001 - 0.01 * 0.005 - 0.007 * 0.007 - 0.005 * 0.02));
  REQUIRE(s.erase(0, square(0.044, -0.03, 0.06, 0.01), ws));  // removes the right piece whole
  CHECK(s.chains(0).size() == 2);
  CHECK(s.area(0) == Approx(0.04 * 0.02 - 0.01 * 0.005 - 0.007 * 0.007));
  REQUIRE(s.erase(0, square(-0.01, -0.03, 0.1, 0.01), ws));  // everything
  CHECK(s.chains(0).empty());
  CHECK(s.area(0) == 0);
}

TEST_CASE("random erasers agree with a raster of the same set operations", "[milling][surface]") {
  // Reference: a second method, pixel counting of  rectangle minus the union of the erasers, and
  // point classification against the same.
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> ux(-0.005, 0.045), uy(-0.025, 0.005), ur(0.0005, 0.006);
  const auto rect = Surface::rectangle(0.04, 0.02);
  Surface s(rect, 1, 0.002);
  EraseWorkspace ws;
  std::vector<std::vector<Vector2d>> erasers;
  for (int i = 0; i < 300; ++i) {
    Vector2d c(ux(rng), uy(rng));
    std::vector<Vector2d> pts, hull;
    int n = 3 + rng() % 12;
    double r = ur(rng);
    for (int k = 0; k < n; ++k) {
      double a = std::uniform_real_distribution<double>(0, 2 * M_PI)(rng);
      pts.push_back(c + r * Vector2d(std::cos(a), std::sin(a)));
    }
    convex_hull(pts, hull);
    if (hull.size() < 3) continue;
    REQUIRE(s.erase(0, hull, ws));
    erasers.push_back(hull);
  }
  auto material = [&](const Vector2d& p) {
    if (!(p.x() > 0 && p.x() < 0.04 && p.y() > -0.02 && p.y() < 0)) return false;
    for (const auto& e : erasers)
      if (in_convex(e, p)) return false;
    return true;
  };
  const int n = 400;
  int count = 0, agree = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Vector2d p(0.04 * (i + 0.5) / n, -0.02 * (j + 0.5) / n);
      bool m = material(p);
      count += m;
      agree += (m == s.contains(0, p));
    }
  const double pixel = 0.04 * 0.02 / (n * n);
  CHECK(s.area(0) == Approx(count * pixel).epsilon(0.01));
  CHECK(agree >= n * n - 40);  // only pixels centred within rounding of a boundary may differ
  CHECK(s.failed_erasures() == 0);
}

namespace {
// Height of the cusp between consecutive tooth paths above their lowest point, for the exact
// trochoidal tip path x = v t +- R sin(alpha), y = -R cos(alpha) near the bottom of the tool:
// by symmetry of the trochoid about its lowest point the cusp lies half a feed away, where
// R sin(alpha) + sign * f N alpha / (2 pi) = f / 2 (sign +1 up-milling, -1 down-milling).
double trochoid_scallop(double R, double f, int N, double sign) {
  double a = f / (2 * R);
  for (int i = 0; i < 50; ++i) {
    double g = R * std::sin(a) + sign * f * N * a / (2 * M_PI) - f / 2;
    double dg = R * std::cos(a) + sign * f * N / (2 * M_PI);
    a -= g / dg;
  }
  return R * (1 - std::cos(a));
}

double simulated_scallop(Rotation rotation, double R, double f, int N) {
  ToolGeometry g;
  g.diameter = 2 * R, g.teeth = N, g.rotation = rotation;
  Tool tool = make_tool(g, 1e-3, 1e-3);
  Surface s(Surface::rectangle(0.06, 0.02), 1, R / 4);
  EraseWorkspace ws;
  const int steps = 720;
  const double dth = 2 * M_PI / steps, dx = f * N / steps;
  Vector2d c(-R - 1e-3, 0);
  double th = 0;
  while (c.x() < 0.03) {
    Vector2d c1 = c + Vector2d(dx, 0);
    erase_swept(tool, s, th, c, th + dth, c1, dth, 0.2 * dth, ws);
    th += dth, c = c1;
  }
  // the machined wall at y = -R between x = 0.01 and 0.025: its highest point above -R
  double top = -1;
  for (const auto& chain : s.chains(0))
    for (const auto& p : chain)
      if (p.x() > 0.01 && p.x() < 0.025 && p.y() < -R + 0.2 * R) top = std::max(top, p.y() + R);
  return top;
}
}  // namespace

TEST_CASE("the wall after a rigid pass has the analytic trochoidal scallop", "[milling][surface]") {
  // Reference: trochoid_scallop (closed-form tip path, solved by Newton); it differs from the
  // circular-path estimate f^2 / (8R) by 14 % here, so the test tells the two apart.
  const double R = 0.005, f = 1e-3;
  double up = simulated_scallop(Rotation::counter_clockwise, R, f, 2);
  double down = simulated_scallop(Rotation::clockwise, R, f, 2);
  CHECK(up == Approx(trochoid_scallop(R, f, 2, +1)).epsilon(0.01));
  CHECK(down == Approx(trochoid_scallop(R, f, 2, -1)).epsilon(0.01));
  CHECK(std::abs(down - f * f / (8 * R)) > 0.1 * down);
}
