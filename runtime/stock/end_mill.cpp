#include "stock/end_mill.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace robomill::stock {
namespace {
using Eigen::Vector3d;
constexpr double inf = std::numeric_limits<double>::infinity();

// Line o + t e_k against the cylinder of radius r about the axis through p (unit w) between
// heights h0 and h1 above p.
bool cylinder_interval(const Vector3d& p, const Vector3d& w, double r, double h0, double h1,
                       const Vector3d& o, int k, double& t0, double& t1) {
  const Vector3d q = o - p;
  const double qw = q.dot(w), ew = w[k];
  // slab h0 <= qw + t ew <= h1
  double a = -inf, b = inf;
  if (std::abs(ew) < 1e-15) {
    if (qw < h0 || qw > h1) return false;
  } else {
    a = (h0 - qw) / ew, b = (h1 - qw) / ew;
    if (a > b) std::swap(a, b);
  }
  // radial: |q_perp + t e_perp|^2 <= r^2
  const Vector3d qp = q - qw * w;
  Vector3d ep = -ew * w;
  ep[k] += 1;
  const double A = ep.squaredNorm(), B = qp.dot(ep), C = qp.squaredNorm() - r * r;
  if (A < 1e-24) {
    if (C > 0) return false;
  } else {
    const double disc = B * B - A * C;
    if (disc < 0) return false;
    const double s = std::sqrt(disc);
    a = std::max(a, (-B - s) / A), b = std::min(b, (-B + s) / A);
  }
  if (!(a <= b)) return false;
  t0 = a, t1 = b;
  return true;
}

bool sphere_interval(const Vector3d& c, double r, const Vector3d& o, int k, double& t0, double& t1) {
  const Vector3d q = o - c;
  const double B = q[k], C = q.squaredNorm() - r * r, disc = B * B - C;
  if (disc < 0) return false;
  const double s = std::sqrt(disc);
  t0 = -B - s, t1 = -B + s;
  return true;
}

// Clips [t0, t1] to the slab h0 <= (o + t e_k - p) . w <= h1.
bool clip_slab(const Vector3d& p, const Vector3d& w, double h0, double h1, const Vector3d& o, int k,
               double& t0, double& t1) {
  const double qw = (o - p).dot(w), ew = w[k];
  if (std::abs(ew) < 1e-15) return qw >= h0 && qw <= h1 && t0 <= t1;
  double a = (h0 - qw) / ew, b = (h1 - qw) / ew;
  if (a > b) std::swap(a, b);
  t0 = std::max(t0, a), t1 = std::min(t1, b);
  return t0 <= t1;
}

// Distance from x to the disc of radius a about centre c, normal w.
double disc_distance(const Vector3d& c, const Vector3d& w, double a, const Vector3d& x) {
  const Vector3d q = x - c;
  const double h = q.dot(w);
  const double r = (q - h * w).norm();
  return r <= a ? std::abs(h) : std::hypot(r - a, h);
}

// Bull nose corner: the points within corner_radius of the disc of radius R - rc at height rc
// (its upper half lies inside the cylinder above, so the union is the tool). The distance along
// the line is convex: a golden-section search finds the nearest point (or a point inside from the
// inner cylinder), bisection the two crossings, inside the bracket of the enclosing cylinder.
bool torus_core_interval(const EndMill& tool, const ToolPose& pose, const Vector3d& o, int k,
                         double& t0, double& t1) {
  const double rc = tool.corner_radius, a = tool.radius - rc;
  double ta, tb;
  if (!cylinder_interval(pose.tip, pose.axis, tool.radius, 0, 2 * rc, o, k, ta, tb)) return false;
  const Vector3d c = pose.tip + rc * pose.axis;
  auto g = [&](double t) {
    Vector3d x = o;
    x[k] += t;
    return disc_distance(c, pose.axis, a, x) - rc;
  };
  double ti0, ti1, inside;
  if (cylinder_interval(pose.tip, pose.axis, a, 0, 2 * rc, o, k, ti0, ti1)) {
    inside = 0.5 * (ti0 + ti1);
  } else {
    double lo = ta, hi = tb;
    const double phi = 0.5 * (std::sqrt(5.0) - 1);
    double x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo), g1 = g(x1), g2 = g(x2);
    for (int i = 0; i < 60 && hi - lo > 1e-12; ++i) {
      if (g1 < 0 || g2 < 0) break;
      if (g1 < g2)
        hi = x2, x2 = x1, g2 = g1, x1 = hi - phi * (hi - lo), g1 = g(x1);
      else
        lo = x1, x1 = x2, g1 = g2, x2 = lo + phi * (hi - lo), g2 = g(x2);
    }
    if (g1 < 0)
      inside = x1;
    else if (g2 < 0)
      inside = x2;
    else
      return false;  // tangent or missing: nothing of measure
  }
  auto root = [&](double out, double in) {  // g(out) >= 0 > g(in)
    for (int i = 0; i < 64 && std::abs(in - out) > 1e-11; ++i) {
      const double m = 0.5 * (in + out);
      (g(m) < 0 ? in : out) = m;
    }
    return 0.5 * (in + out);
  };
  t0 = g(ta) < 0 ? ta : root(ta, inside);
  t1 = g(tb) < 0 ? tb : root(tb, inside);
  return true;
}
}  // namespace

EndMill make_end_mill(EndShape shape, double radius, double corner_radius, double flute_length) {
  if (!(radius > 0) || !std::isfinite(radius)) throw UserError("the tool radius must be positive");
  if (!(flute_length > 0) || !std::isfinite(flute_length)) throw UserError("the flute length must be positive");
  EndMill t;
  t.shape = shape, t.radius = radius, t.flute_length = flute_length;
  if (shape == EndShape::flat) t.corner_radius = 0;
  if (shape == EndShape::ball) t.corner_radius = radius;
  if (shape == EndShape::bull) {
    if (!(corner_radius > 0) || !(corner_radius < radius))
      throw UserError("a bull-nose tool's corner radius must be positive and less than its radius");
    t.corner_radius = corner_radius;
  }
  if (t.flute_length < t.corner_radius)
    throw UserError("the flute length must be at least the corner radius (the rounded end is part of the flutes)");
  return t;
}

double profile_radius(const EndMill& tool, double h) {
  const double rc = tool.corner_radius;
  if (h >= rc) return tool.radius;
  const double d = rc - std::max(h, 0.0);
  return tool.radius - rc + std::sqrt(std::max(0.0, rc * rc - d * d));
}

bool line_interval(const EndMill& tool, const ToolPose& pose, const Vector3d& o, int k, double& t0,
                   double& t1) {
  const double rc = tool.corner_radius;
  const double ew = pose.axis[k];
  if (std::abs(ew) > 1 - 1e-12 || std::abs(ew) < 1e-12) {  // along or across the axis: the profile
    const Vector3d q = o - pose.tip;
    const double qw = q.dot(pose.axis);
    const Vector3d qp = q - qw * pose.axis;
    if (std::abs(ew) > 0.5) {  // the radius is fixed: the lowest height of the profile at it
      const double r = qp.norm(), a = tool.radius - rc;
      if (r > tool.radius) return false;
      const double h = r <= a ? 0.0 : rc - std::sqrt(std::max(0.0, rc * rc - (r - a) * (r - a)));
      t0 = (h - qw) / ew, t1 = (tool.flute_length - qw) / ew;
      if (t0 > t1) std::swap(t0, t1);
      return true;
    }
    if (qw < 0 || qw > tool.flute_length) return false;  // the height is fixed: a chord of its circle
    const double rho = profile_radius(tool, qw);
    const double B = qp[k], C = qp.squaredNorm() - rho * rho, disc = B * B - C;
    if (disc < 0) return false;
    const double sq = std::sqrt(disc);
    t0 = -B - sq, t1 = -B + sq;
    return true;
  }
  double a0, a1;
  bool hit = cylinder_interval(pose.tip, pose.axis, tool.radius, rc, tool.flute_length, o, k, a0, a1);
  if (tool.shape == EndShape::flat) {
    t0 = a0, t1 = a1;
    return hit;
  }
  double b0, b1;
  const bool end = tool.shape == EndShape::ball
                       ? sphere_interval(pose.tip + rc * pose.axis, rc, o, k, b0, b1)
                       : torus_core_interval(tool, pose, o, k, b0, b1);
  // only the end below the cylinder (its upper half may reach past a short flute length)
  if (!end || !clip_slab(pose.tip, pose.axis, 0, rc, o, k, b0, b1)) {
    t0 = a0, t1 = a1;
    return hit;
  }
  if (!hit) {
    t0 = b0, t1 = b1;
    return true;
  }
  t0 = std::min(a0, b0), t1 = std::max(a1, b1);  // convex union: one interval
  return true;
}

void bounding_box(const EndMill& tool, const ToolPose& pose, Vector3d& lo, Vector3d& hi) {
  const Vector3d top = pose.tip + tool.flute_length * pose.axis;
  for (int k = 0; k < 3; ++k) {
    const double e = tool.radius * std::sqrt(std::max(0.0, 1 - pose.axis[k] * pose.axis[k]));
    lo[k] = std::min(pose.tip[k], top[k]) - e;
    hi[k] = std::max(pose.tip[k], top[k]) + e;
  }
}

}  // namespace robomill::stock
