#include "stock/end_mill.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "core/error.hpp"

using namespace robomill::stock;
using Eigen::Vector3d;

namespace {
// Reference: membership from the tool's definition (height along the axis, distance from it,
// the profile's radius at that height), not from the line algebra.
bool inside(const EndMill& tool, const ToolPose& pose, const Vector3d& x) {
  const Vector3d q = x - pose.tip;
  const double h = q.dot(pose.axis);
  if (h < 0 || h > tool.flute_length) return false;
  return (q - h * pose.axis).norm() <= profile_radius(tool, h);
}
}  // namespace

TEST_CASE("a line's interval through an end mill matches point membership at its ends", "[stock][end_mill]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  for (EndShape shape : {EndShape::flat, EndShape::ball, EndShape::bull}) {
    const EndMill tool = make_end_mill(shape, 0.005, 0.002, 0.02);
    int hits = 0;
    for (int n = 0; n < 3000; ++n) {
      ToolPose pose;
      pose.tip = Vector3d(U(rng), U(rng), U(rng)) * 1e-3;
      pose.axis = Vector3d(U(rng), U(rng), 1 + U(rng)).normalized();
      const int k = n % 3;
      Vector3d o = Vector3d(U(rng), U(rng), U(rng)) * 0.008 + pose.tip + 0.004 * pose.axis;
      o[k] = 0;
      double t0, t1;
      const bool hit = line_interval(tool, pose, o, k, t0, t1);
      // sample the line: every inside point lies in [t0, t1], the ends are on the boundary
      const double eps = 1e-9;
      if (hit) {
        ++hits;
        Vector3d a = o, b = o, am = o, bp = o;
        a[k] = t0 + eps, b[k] = t1 - eps, am[k] = t0 - eps, bp[k] = t1 + eps;
        if (t1 - t0 > 4 * eps) {
          CHECK(inside(tool, pose, a));
          CHECK(inside(tool, pose, b));
        }
        CHECK_FALSE(inside(tool, pose, am));
        CHECK_FALSE(inside(tool, pose, bp));
      }
      for (int i = 0; i <= 200; ++i) {
        Vector3d x = o;
        x[k] = -0.03 + 0.06 * i / 200;
        if (inside(tool, pose, x)) {
          REQUIRE(hit);
          CHECK(x[k] >= t0 - 1e-12);
          CHECK(x[k] <= t1 + 1e-12);
        }
      }
    }
    CHECK(hits > 500);  // the sample meets the tool often
  }
}

TEST_CASE("end mill dimensions are checked", "[stock][end_mill]") {
  CHECK_THROWS_AS(make_end_mill(EndShape::flat, -1, 0, 0.01), robomill::UserError);
  CHECK_THROWS_AS(make_end_mill(EndShape::flat, 0.005, 0, std::nan("")), robomill::UserError);
  CHECK_THROWS_AS(make_end_mill(EndShape::bull, 0.005, 0.005, 0.02), robomill::UserError);
  CHECK_THROWS_AS(make_end_mill(EndShape::bull, 0.005, 0, 0.02), robomill::UserError);
  CHECK_THROWS_AS(make_end_mill(EndShape::ball, 0.005, 0, 0.004), robomill::UserError);
  CHECK(make_end_mill(EndShape::ball, 0.005, 0, 0.02).corner_radius == 0.005);
  CHECK(profile_radius(make_end_mill(EndShape::ball, 0.005, 0, 0.02), 0.001) ==
        Approx(std::sqrt(0.005 * 0.005 - 0.004 * 0.004)));  // a circle of the radius
}
