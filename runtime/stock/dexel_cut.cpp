#include "stock/dexel_cut.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace robomill::stock {
namespace {
using Eigen::Vector2d;
using Eigen::Vector3d;

double cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Clips [t0, t1] of the planar line o + t e to the wedge from c between directions da and db
// (counter-clockwise, less than pi apart).
bool wedge_clip(const Vector2d& c, const Vector2d& o, const Vector2d& e, const Vector2d& da, const Vector2d& db,
                double& t0, double& t1) {
  const Vector2d q = o - c;
  auto half = [&](double beta, double alpha) {  // beta + alpha t >= 0
    if (std::abs(alpha) < 1e-300) return beta >= 0;
    const double t = -beta / alpha;
    if (alpha > 0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
    return true;
  };
  if (!half(cross(da, q), cross(da, e))) return false;
  if (!half(cross(q, db), cross(e, db))) return false;
  return t0 < t1;
}

double wrap(double a) {  // to [0, 2 pi)
  a = std::fmod(a, 2 * M_PI);
  return a < 0 ? a + 2 * M_PI : a;
}
}  // namespace

DexelCutter make_dexel_cutter(const EndMill& shape, const milling::ToolGeometry& geometry) {
  if (shape.shape != EndShape::flat)
    throw UserError("the cut on the dexel stock models flat end mills so far (ball and bull-nose teeth not yet)");
  if (geometry.runout_offset != 0) throw UserError("the cut on the dexel stock does not model runout yet");
  DexelCutter c;
  c.shape = shape;
  c.teeth = milling::make_tool(geometry, shape.flute_length, shape.flute_length);
  if (std::abs(c.teeth.radius - shape.radius) > 1e-12 * shape.radius)
    throw UserError("the tool's diameter and its solid's radius differ");
  c.lag_per_height = std::tan(geometry.helix_angle) / shape.radius;
  return c;
}

void remove_swept_by_teeth(DexelStock& stock, const DexelCutter& cutter, double theta0, const Vector3d& tip0,
                           double theta1, const Vector3d& tip1, double max_angle_step, double overlap) {
  const double R = cutter.shape.radius, L = cutter.shape.flute_length, kappa = cutter.lag_per_height;
  const double dir = cutter.teeth.direction;
  const int steps = std::max(1, int(std::ceil(std::abs(theta1 - theta0) / max_angle_step)));
  const double delta = (theta1 - theta0) / steps, span = std::abs(delta) + overlap;
  const Vector3d& lo = stock.lower();
  const Vector3d& hi = stock.upper();
  const Vector3d& cell = stock.cell();
  const DexelGrid &gx = stock.grid(0), &gy = stock.grid(1), &gz = stock.grid(2);
  const double tol = stock.tolerance();
  for (int s = 0; s < steps; ++s) {
    const double ts = theta0 + s * delta;
    const Vector3d tip = tip0 + (tip1 - tip0) * (double(s + 1) / steps);
    const Vector2d c = tip.head<2>();
    // heights of the tool inside the stock
    const double h0 = std::max(0.0, lo.z() - tip.z()), h1 = std::min(L, hi.z() - tip.z());
    if (h0 > h1) continue;
    for (int j = 0; j < cutter.teeth.teeth; ++j) {
      // the arc swept at height h runs counter-clockwise from A + sigma kappa h over `span`
      const double tau = cutter.teeth.tooth_angle[size_t(j)];
      const double A = dir > 0 ? ts - overlap + tau : -(ts + delta + tau), sigma = dir > 0 ? -1.0 : 1.0;
      auto arc_start = [&](double h) { return A + sigma * kappa * h; };
      // the sector's bounding box over the heights in the stock
      const double a_lo = std::min(arc_start(h0), arc_start(h1)), a_hi = std::max(arc_start(h0), arc_start(h1)) + span;
      Vector2d blo = c, bhi = c;
      if (a_hi - a_lo >= M_PI) {
        blo -= Vector2d(R, R), bhi += Vector2d(R, R);
      } else {
        for (double a : {a_lo, a_hi}) {
          const Vector2d p = c + R * Vector2d(std::cos(a), std::sin(a));
          blo = blo.cwiseMin(p), bhi = bhi.cwiseMax(p);
        }
        for (int q = int(std::ceil(a_lo / (M_PI / 2))); q * (M_PI / 2) <= a_hi; ++q) {
          const double a = q * (M_PI / 2);
          const Vector2d p = c + R * Vector2d(std::cos(a), std::sin(a));
          blo = blo.cwiseMin(p), bhi = bhi.cwiseMax(p);
        }
      }
      auto index_range = [&](int axis, double a, double b, int& i0, int& i1) {
        i0 = std::max(0, int(std::ceil((a - lo[axis]) / cell[axis] - 0.5)));
        i1 = std::min(stock.cells(axis) - 1, int(std::floor((b - lo[axis]) / cell[axis] - 0.5)));
      };
      int ix0, ix1, iy0, iy1, iz0, iz1;
      index_range(0, blo.x(), bhi.x(), ix0, ix1);
      index_range(1, blo.y(), bhi.y(), iy0, iy1);
      index_range(2, tip.z() + h0, tip.z() + h1, iz0, iz1);
      // x lines (u = y, v = z) and y lines (u = z, v = x): planar wedges at their height
      for (int iz = iz0; iz <= iz1; ++iz) {
        const double z = stock.centre(2, iz), h = z - tip.z();
        if (h < 0 || h > L) continue;
        const double a = arc_start(h);
        const Vector2d da(std::cos(a), std::sin(a)), db(std::cos(a + span), std::sin(a + span));
        for (int iy = iy0; iy <= iy1; ++iy) {
          const double y = stock.centre(1, iy), dy = y - c.y();
          if (std::abs(dy) > R) continue;
          const double w = std::sqrt(R * R - dy * dy);
          double t0 = std::max(c.x() - w, blo.x()), t1 = std::min(c.x() + w, bhi.x());
          // no material on the chord within the sector's box: nothing to clip
          const size_t idx = size_t(iy) + size_t(gx.nu) * iz;
          if (gx.top[idx] <= t0 + tol || gx.bottom[idx] >= t1 - tol) continue;
          if (wedge_clip(c, Vector2d(0, y), Vector2d(1, 0), da, db, t0, t1)) stock.cut_line(0, iy, iz, t0, t1);
        }
        for (int ix = ix0; ix <= ix1; ++ix) {
          const double x = stock.centre(0, ix), dx = x - c.x();
          if (std::abs(dx) > R) continue;
          const double w = std::sqrt(R * R - dx * dx);
          double t0 = std::max(c.y() - w, blo.y()), t1 = std::min(c.y() + w, bhi.y());
          const size_t idx = size_t(iz) + size_t(gy.nu) * ix;
          if (gy.top[idx] <= t0 + tol || gy.bottom[idx] >= t1 - tol) continue;
          if (wedge_clip(c, Vector2d(x, 0), Vector2d(0, 1), da, db, t0, t1)) stock.cut_line(1, iz, ix, t0, t1);
        }
      }
      // z lines: at a fixed angle the helical edge passes over a range of heights
      for (int iy = iy0; iy <= iy1; ++iy)
        for (int ix = ix0; ix <= ix1; ++ix) {
          const Vector2d d(stock.centre(0, ix) - c.x(), stock.centre(1, iy) - c.y());
          if (d.squaredNorm() > R * R) continue;
          const size_t idx = size_t(ix) + size_t(gz.nu) * iy;  // cut down to the tool's reach already
          if (gz.top[idx] <= tip.z() + h0 + tol || gz.bottom[idx] >= tip.z() + h1 - tol) continue;
          const double alpha = std::atan2(d.y(), d.x());
          if (kappa == 0) {
            if (wrap(alpha - A) <= span) stock.cut_line(2, ix, iy, tip.z() + h0, tip.z() + h1);
            continue;
          }
          // g(h) = alpha - A - sigma kappa h must lie in [2 pi m, 2 pi m + span]
          const double g0 = alpha - A - sigma * kappa * h0, g1 = alpha - A - sigma * kappa * h1;
          const double gmin = std::min(g0, g1), gmax = std::max(g0, g1);
          for (int m = int(std::floor((gmin - span) / (2 * M_PI))); 2 * M_PI * m <= gmax; ++m) {
            double ha = (alpha - A - 2 * M_PI * m) / (sigma * kappa);
            double hb = (alpha - A - 2 * M_PI * m - span) / (sigma * kappa);
            if (ha > hb) std::swap(ha, hb);
            ha = std::max(ha, h0), hb = std::min(hb, h1);
            if (ha < hb) stock.cut_line(2, ix, iy, tip.z() + ha, tip.z() + hb);
          }
        }
    }
  }
}

Eigen::Vector3d dexel_cutting_force(const DexelStock& stock, const DexelCutter& cutter, const milling::CuttingLaw& law,
                                    double theta, const Vector3d& tip, DexelChips& chips) {
  const double R = cutter.shape.radius, L = cutter.shape.flute_length;
  const int teeth = cutter.teeth.teeth, rows = stock.cells(2);
  if (chips.chip.rows() != teeth || chips.chip.cols() != rows) chips.chip.resize(teeth, rows);
  chips.chip.setZero();
  Vector3d force = Vector3d::Zero();
  const Vector3d& lo = stock.lower();
  const Vector3d& cell = stock.cell();
  const double tol = stock.tolerance();
  const double cos_helix = std::cos(cutter.teeth.helix_angle);
  const int iz0 = std::max(0, int(std::ceil((tip.z() - lo.z()) / cell.z() - 0.5)));
  const int iz1 = std::min(rows - 1, int(std::floor((tip.z() + L - lo.z()) / cell.z() - 0.5)));
  for (int iz = iz0; iz <= iz1; ++iz) {
    const double z = stock.centre(2, iz), h = z - tip.z();
    if (h < 0 || h > L) continue;
    const double db = cell.z();  // the disc is the row's cell
    const double dS = law.edge_per == milling::EdgeMeasure::edge_length ? db / cos_helix : db;
    for (int j = 0; j < teeth; ++j) {
      const double phi = edge_angle(cutter, j, h, theta);
      const Vector2d n(std::cos(phi), std::sin(phi));
      const Vector2d P = tip.head<2>() + R * n;
      // the grid whose lines run closest to the normal; its lines in this row bracketing P
      const int k = std::abs(n.x()) >= std::abs(n.y()) ? 0 : 1, a = 1 - k;  // a: the in-plane axis across them
      const double nk = n[k];
      const double f = (P[a] - lo[a]) / cell[a] - 0.5;
      const int i0 = int(std::floor(f));
      const double wgt = f - i0;
      double chip = 0;
      for (int q = 0; q < 2; ++q) {
        const int i = i0 + q;
        if (i < 0 || i >= stock.cells(a)) continue;
        const double across = stock.centre(a, i) - tip[a];
        if (std::abs(across) > R) continue;
        const double w = std::sqrt(R * R - across * across);
        const double t0 = tip[k] - w, t1 = tip[k] + w;
        // x lines are indexed (y, z), y lines (z, x)
        const DexelGrid& g = stock.grid(k);
        const size_t idx = k == 0 ? size_t(i) + size_t(g.nu) * iz : size_t(iz) + size_t(g.nu) * i;
        double len = 0;
        for (const Segment& sgm : g.line[idx]) {
          if (nk < 0) {  // P on the -k side: the line enters the tool at t0
            if (sgm.lo <= t0 + tol && sgm.hi > t0) len = std::min(sgm.hi, t1) - t0;
          } else if (sgm.lo < t1 && sgm.hi >= t1 - tol) {
            len = t1 - std::max(sgm.lo, t0);
          }
        }
        chip += (q == 0 ? 1 - wgt : wgt) * len * std::abs(nk);
      }
      chips.chip(j, iz) = chip;
      if (!(chip > 0)) continue;
      const bool ramping = chip < law.edge_ramp;
      const double x = chip / law.edge_ramp, ramp = ramping ? x * (4 - 3 * x) : 1.0;
      const double Ft = law.Kte * dS * ramp + law.Ktc * chip * db;
      const double Fr = law.Kre * dS * ramp + law.Krc * chip * db;
      const double Fa = law.Kae * dS * ramp + law.Kac * chip * db;
      const Vector2d tangential = cutter.teeth.direction * Vector2d(-n.y(), n.x());
      force.head<2>() += -Ft * tangential - Fr * n;
      force.z() += Fa;
    }
  }
  return force;
}

}  // namespace robomill::stock
