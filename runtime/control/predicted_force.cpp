#include "control/predicted_force.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace robomill::control {

namespace {
// N/(2 pi) times the integral over the engaged front-half angles of one tooth's force (axes: feed,
// left of the feed, +z), by the midpoint rule.
template <class Engaged>
Eigen::Vector3d mean_force(const CutPrediction& cut, double c, double depth, Engaged engaged) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  if (!(depth > 0) || !(c > 0)) return sum;
  const milling::CuttingLaw& law = cut.law;
  const double db = depth;
  const double dS = law.edge_per == milling::EdgeMeasure::edge_length ? depth / std::cos(cut.helix_angle) : depth;
  const double turn = cut.rotation == milling::Rotation::counter_clockwise ? 1.0 : -1.0;
  auto tooth = [&](double alpha) {  // one tooth's force at alpha
    const Eigen::Vector2d radial(std::cos(alpha), std::sin(alpha));
    const Eigen::Vector2d tangential = turn * Eigen::Vector2d(-radial.y(), radial.x());  // the tooth's motion
    const double h = c * radial.x();
    // the edge force's ramp over the first edge_ramp of chip, as forces.cpp
    const double x = h / law.edge_ramp, w = h < law.edge_ramp ? x * (4 - 3 * x) : 1.0;
    const double Ft = law.Kte * dS * w + law.Ktc * h * db;
    const double Fr = law.Kre * dS * w + law.Krc * h * db;
    const double Fa = law.Kae * dS * w + law.Kac * h * db;
    const Eigen::Vector2d f = -Ft * tangential - Fr * radial;
    return Eigen::Vector3d(f.x(), f.y(), Fa);
  };
  // cells of the front half, each integrated by its midpoint where both ends are engaged; a cell
  // whose ends differ has its engagement boundary found by bisection and its engaged part taken
  // (the force jumps there: an edge of the stock or of the path's own cut)
  const double step = M_PI / cut.angles;
  bool inside = engaged(-M_PI / 2);
  for (int i = 0; i < cut.angles; ++i) {
    const double lo = -M_PI / 2 + i * step, hi = lo + step;
    const bool next = engaged(hi);
    if (inside && next) {
      sum += tooth(lo + 0.5 * step) * step;
    } else if (inside != next) {
      double in = inside ? lo : hi, out = inside ? hi : lo;
      for (int k = 0; k < 40; ++k) {
        const double mid = 0.5 * (in + out);
        (engaged(mid) ? in : out) = mid;
      }
      const double a = inside ? lo : out, b = inside ? out : hi;
      sum += tooth(0.5 * (a + b)) * (b - a);
    }
    inside = next;
  }
  return sum * (cut.teeth / (2 * M_PI));
}
}  // namespace

Eigen::Vector3d mean_force_in_band(const CutPrediction& cut, double c, double depth, double s_low, double s_high) {
  return mean_force(cut, c, depth, [&](double alpha) {
    const double s = cut.radius * std::sin(alpha);
    return s >= s_low && s <= s_high;
  });
}

PredictedCuttingForce::PredictedCuttingForce(const CutPrediction& cut, const LineTrajectory& trajectory)
    : cut_(cut), trajectory_(trajectory) {
  if (!(cut_.radius > 0) || cut_.teeth < 1 || !(cut_.spindle_speed > 0) || cut_.angles < 1)
    throw UserError("the predicted cutting force needs a tool radius, teeth and a spindle speed");
  if (!(cut_.box.minCoeff() > 0))
    throw UserError("the predicted cutting force needs a box workpiece ([milling] workpiece = { size = [lx, ly, lz] })");
  near_.reserve(trajectory_.toolpath ? trajectory_.toolpath->segments().size() + 1 : 1);
}

PredictedCuttingForce::Engagement PredictedCuttingForce::engagement(double t) const {
  Engagement e;
  auto local = [&](double time) { return Eigen::Vector3d(cut_.workpiece_rotation.transpose() * (trajectory_.position(time) - cut_.workpiece_origin)); };
  e.tip = local(t);
  // the nominal speed by a central difference (the set point's speed is continuous: trapezoids)
  const double dt = 1e-6;
  const Eigen::Vector3d ahead = local(t + dt), behind = local(t - dt);
  const Eigen::Vector2d v = (ahead - behind).head<2>() / (2 * dt);
  const double speed = v.norm();
  if (speed > 1e-12) e.feed = v / speed;
  e.feed_per_tooth = speed * 2 * M_PI / (cut_.teeth * cut_.spindle_speed);
  e.depth = std::clamp(-e.tip.z(), 0.0, cut_.box.z());
  return e;
}

void PredictedCuttingForce::gather(const Eigen::Vector3d& tip, double elapsed) const {
  near_.clear();  // (reserved for every move and the line: no allocation)
  auto keep = [&](const ToolpathSegment& s) {
    if (std::min(s.from.z(), s.to.z()) >= 0) return;  // above the top face: nothing removed
    if (s.distance(tip, true) < 2 * cut_.radius) near_.push_back(s);  // its disc can reach the tool's
  };
  if (!trajectory_.toolpath) {  // a line: from its start to the tool
    ToolpathSegment line;
    line.from = cut_.workpiece_rotation.transpose() * (trajectory_.start - cut_.workpiece_origin);
    line.to = tip;
    keep(line);
    return;
  }
  const Toolpath& path = *trajectory_.toolpath;
  if (path.segments().empty()) return;
  const long k = path.segment_index(elapsed);
  for (long i = 0; i <= k; ++i) {
    ToolpathSegment s = path.segments()[size_t(i)];
    if (i == k) {  // the move under way, up to the tool
      const double travelled = elapsed < s.start_time ? 0.0 : path.travelled(elapsed);
      if (s.arc && s.length > 0) s.sweep *= travelled / s.length;
      s.to = tip;
    }
    keep(s);
  }
}

bool PredictedCuttingForce::swept(const Eigen::Vector2d& p) const {
  // a point on a swept disc's boundary is not swept: the front half's tips sit there
  const double within = cut_.radius * (1 - 1e-9);
  const Eigen::Vector3d q(p.x(), p.y(), 0);
  for (const ToolpathSegment& s : near_)
    if (s.distance(q, true) < within) return true;
  return false;
}

Eigen::Vector3d PredictedCuttingForce::force(double t) const {
  const Engagement e = engagement(t);
  if (!(e.depth > 0) || !(e.feed_per_tooth > 0)) return Eigen::Vector3d::Zero();
  const Eigen::Vector2d left(-e.feed.y(), e.feed.x());
  gather(e.tip, t - trajectory_.start_time);
  const Eigen::Vector3d f = mean_force(cut_, e.feed_per_tooth, e.depth, [&](double alpha) {
    const Eigen::Vector2d p = e.tip.head<2>() + cut_.radius * (std::cos(alpha) * e.feed + std::sin(alpha) * left);
    if (p.x() < 0 || p.x() > cut_.box.x() || p.y() > 0 || p.y() < -cut_.box.y()) return false;  // outside the stock
    return !swept(p);
  });
  const Eigen::Vector3d workpiece = f.x() * Eigen::Vector3d(e.feed.x(), e.feed.y(), 0) +
                                    f.y() * Eigen::Vector3d(left.x(), left.y(), 0) + Eigen::Vector3d(0, 0, f.z());
  return cut_.workpiece_rotation * workpiece;
}

}  // namespace robomill::control
