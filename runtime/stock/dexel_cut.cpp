#include "stock/dexel_cut.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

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

void tool_frame(const Vector3d& w, Vector3d& e1, Vector3d& e2) {
  if (w.z() > -1 + 1e-9) {  // +x turned by the smallest rotation taking +z to w
    const double s = 1 / (1 + w.z());
    e1 = Vector3d(1 - w.x() * w.x() * s, -w.x() * w.y() * s, -w.x());
  } else {
    e1 = Vector3d::UnitX();  // the tool upside down: any
  }
  e1 = (e1 - e1.dot(w) * w).normalized();
  e2 = w.cross(e1);
}

Vector3d lead_tilt_axis(const Vector2d& feed, double lead, double tilt) {
  const Vector2d f = feed.normalized();
  const Vector3d fx(f.x(), f.y(), 0), left(-f.y(), f.x(), 0);
  return (std::sin(lead) * std::cos(tilt) * fx + std::sin(tilt) * left +
          std::cos(lead) * std::cos(tilt) * Vector3d::UnitZ())
      .normalized();
}

std::vector<EdgeElement> edge_elements(const DexelCutter& cutter, double size) {
  const double R = cutter.shape.radius, rc = cutter.shape.corner_radius, a = R - rc, L = cutter.shape.flute_length;
  const double lag = cutter.lag_per_height;
  std::vector<EdgeElement> out;
  if (a > 0) {  // the end edge, from the centre to the corner (flat: to the rim)
    const int n = std::max(1, int(std::ceil(a / size)));
    for (int i = 0; i < n; ++i) out.push_back({0, (i + 0.5) * a / n, 0, a / n, a / n, 0});
  }
  if (rc > 0) {  // the corner: angular elements on the hemisphere or the torus
    const int n = std::max(2, int(std::ceil(rc * M_PI / 2 / size)));
    const double dk = M_PI / 2 / n;
    for (int i = 0; i < n; ++i) {
      const double k = (i + 0.5) * dk, r = a + rc * std::sin(k), db = rc * dk;
      out.push_back({rc * (1 - std::cos(k)), r, k, db, std::hypot(db, r * lag * rc * std::sin(k) * dk), 1});
    }
  }
  if (L > rc) {  // the flank: axial discs
    const int n = std::max(1, int(std::ceil((L - rc) / size)));
    const double dz = (L - rc) / n;
    for (int i = 0; i < n; ++i) out.push_back({rc + (i + 0.5) * dz, R, M_PI / 2, dz, std::hypot(dz, R * lag * dz), 2});
  }
  return out;
}

namespace {
// The line (iu, iv) of the grid along k: its origin (0 along k) and its index.
Vector3d line_origin(const DexelStock& stock, const DexelGrid& g, int iu, int iv) {
  Vector3d o = Vector3d::Zero();
  o[g.u] = stock.centre(g.u, iu), o[g.v] = stock.centre(g.v, iv);
  return o;
}

double signed_angle(const Vector2d& a, const Vector2d& b) { return std::atan2(cross(a, b), a.dot(b)); }

// The parts of [t0, t1] of the line o + t e_k (k its grid's axis) inside the helicoidal wedge of
// one sub-step of a tooth: the points whose angle about the axis (from e1, counter-clockwise
// about w), less A + sigma kappa h (h their height above the tip), lies in [0, span] (mod 2 pi).
// Along a line, the angle relative to the wedge, rho(t), is an arctangent plus a linear term: it
// has at most two extrema (found in closed form), and on each monotone piece its crossings of the
// wedge's edges are found by bisection.
template <class Cut>
void helicoid_clip(const Vector3d& q0, int k, const Vector3d& w, const Vector3d& e1, const Vector3d& e2, double A,
                   double sk, double span, double t0, double t1, Cut&& cut) {
  const Vector2d P0(q0.dot(e1), q0.dot(e2)), Pe(e1[k], e2[k]);
  const double qw = q0.dot(w), ew = w[k], c = sk * ew;  // a(t) = A + sk (qw + t ew)
  auto a_of = [&](double t) { return A + sk * (qw + t * ew); };
  auto p_of = [&](double t) { return Vector2d(P0 + t * Pe); };
  if (std::abs(c) < 1e-300) {  // the wedge does not turn along the line: two half-planes
    const double a = a_of(0.5 * (t0 + t1));
    if (wedge_clip(Vector2d::Zero(), P0, Pe, Vector2d(std::cos(a), std::sin(a)),
                   Vector2d(std::cos(a + span), std::sin(a + span)), t0, t1))
      cut(t0, t1);
    return;
  }
  const double m2 = Pe.squaredNorm(), K = cross(P0, Pe);
  // pieces where rho is monotone (the line through the axis: the angle jumps by pi at its foot)
  double cuts[4];
  int nc = 0;
  if (m2 > 1e-24) {
    const double ts = -P0.dot(Pe) / m2;
    if (std::abs(K) < 1e-12 * std::sqrt(m2)) {
      cuts[nc++] = ts;
    } else if (K / c > 0) {  // K / (m2 s^2 + K^2 / m2) = c
      const double s2 = (K / c - K * K / m2) / m2;
      if (s2 > 0) cuts[nc++] = ts - std::sqrt(s2), cuts[nc++] = ts + std::sqrt(s2);
    }
  }
  double bounds[6];
  int nb = 0;
  bounds[nb++] = t0;
  for (int i = 0; i < nc; ++i)
    if (cuts[i] > t0 && cuts[i] < t1) bounds[nb++] = cuts[i];
  bounds[nb++] = t1;
  for (int piece = 0; piece + 1 < nb; ++piece) {
    const double ta = bounds[piece], tb = bounds[piece + 1];
    if (!(tb > ta)) continue;
    // rho on the piece, continuous: from its start
    const double tm = 0.5 * (ta + tb);
    const Vector2d pm = p_of(tm);
    if (pm.squaredNorm() < 1e-30) continue;
    const double rho_m = std::atan2(pm.y(), pm.x()) - a_of(tm);
    auto rho = [&](double t) {
      const Vector2d p = p_of(t);
      return rho_m + (p.squaredNorm() < 1e-30 ? 0.0 : signed_angle(pm, p)) - sk * ew * (t - tm);
    };
    const double ra = rho(ta), rb = rho(tb);
    const bool up = rb >= ra;
    const double lo = std::min(ra, rb), hi = std::max(ra, rb);
    // where rho(t) = target on the piece (monotone): Newton's method on rho' = (p x Pe) / |p|^2
    // - c inside the bracket, bisection when a step leaves it; to 1e-14 m (the bisection this
    // replaces stopped at 1e-12 m, after about 40 arctangents)
    const double sgn = up ? 1.0 : -1.0;
    auto solve = [&](double target) {
      if (target <= lo) return up ? ta : tb;
      if (target >= hi) return up ? tb : ta;
      double x0 = ta, x1 = tb;  // g = sgn (rho - target): g(x0) < 0 <= g(x1)
      const double g0 = sgn * (ra - target), g1 = sgn * (rb - target);
      double x = g1 > g0 ? x0 - g0 * (x1 - x0) / (g1 - g0) : 0.5 * (x0 + x1);
      for (int i = 0; i < 100 && x1 - x0 > 1e-14; ++i) {
        if (!(x > x0 && x < x1)) x = 0.5 * (x0 + x1);
        const Vector2d p = p_of(x);
        const double p2 = p.squaredNorm(), g = sgn * (rho(x) - target);
        (g < 0 ? x0 : x1) = x;
        const double slope = p2 < 1e-30 ? 0.0 : sgn * (cross(p, Pe) / p2 - c);
        if (!(slope > 0)) {
          x = 0.5 * (x0 + x1);
          continue;
        }
        const double next = x - g / slope;
        if (std::abs(next - x) < 1e-14) {
          x = std::clamp(next, x0, x1);
          break;
        }
        x = next;
      }
      return std::clamp(x, x0, x1);
    };
    for (int m = int(std::floor((lo - span) / (2 * M_PI))); 2 * M_PI * m <= hi; ++m) {
      const double ea = solve(2 * M_PI * m), eb = solve(2 * M_PI * m + span);
      const double s0 = std::min(ea, eb), s1 = std::max(ea, eb);
      if (s1 > s0) cut(s0, s1);
    }
  }
}

// One edge of a wedge (a direction (p, q) from the wedge's apex, the line's coordinate first)
// on the lines parallel to the first axis at offset d across: the half-plane left of the
// direction (left = true) or right of it bounds the coordinate t - c by d p / q, from below or
// above by the sign of q; q = 0: all the line or none by the sign of d p.
struct RowClip {
  double ratio = 0, q = 0, p = 0;
  bool left = true;
  static RowClip of(double p, double q, bool left) {
    RowClip r;
    r.p = p, r.q = q, r.left = left;
    r.ratio = std::abs(q) < 1e-300 ? 0.0 : p / q;
    return r;
  }
  // left: p d - q (t - c) >= 0; right: q (t - c) - p d >= 0
  bool clip(double c, double d, double& t0, double& t1) const {
    if (std::abs(q) < 1e-300) return left ? p * d >= 0 : -p * d >= 0;
    const double t = c + d * ratio;
    if ((q > 0) == left)
      t1 = std::min(t1, t);
    else
      t0 = std::max(t0, t);
    return t0 < t1;
  }
};

// std::ceil and std::floor to an int, exactly, without the library call (|x| clamped to 1e9: the
// index ranges they give are clamped to the grid anyway)
inline int ceil_int(double x) {
  x = std::clamp(x, -1e9, 1e9);
  const int i = int(x);
  return i + (double(i) < x);
}
inline int floor_int(double x) {
  x = std::clamp(x, -1e9, 1e9);
  const int i = int(x);
  return i - (double(i) > x);
}

// The box of the sector of radius R about c between angles a and a + span (span < pi; da, db
// their directions): its two rim ends, the centre and the rim's extremes it passes.
void sector_box(const Vector2d& c, double R, double a, double span, const Vector2d& da, const Vector2d& db,
                Vector2d& lo, Vector2d& hi) {
  if (span >= M_PI) {
    lo = c - Vector2d(R, R), hi = c + Vector2d(R, R);
    return;
  }
  lo = c.cwiseMin(c + R * da).cwiseMin(c + R * db);
  hi = c.cwiseMax(c + R * da).cwiseMax(c + R * db);
  for (long q = long(std::ceil(a / (M_PI / 2))); q * (M_PI / 2) <= a + span; ++q) {
    switch (((q % 4) + 4) % 4) {
      case 0: hi.x() = c.x() + R; break;
      case 1: hi.y() = c.y() + R; break;
      case 2: lo.x() = c.x() - R; break;
      default: lo.y() = c.y() - R; break;
    }
  }
}

// The range of c cos(a - psi) over a in [a0, a1].
void cosine_range(double c, double psi, double a0, double a1, double& lo, double& hi) {
  if (a1 - a0 >= 2 * M_PI) {
    lo = -c, hi = c;
    return;
  }
  lo = std::min(c * std::cos(a0 - psi), c * std::cos(a1 - psi));
  hi = std::max(c * std::cos(a0 - psi), c * std::cos(a1 - psi));
  if (std::ceil((a0 - psi) / (2 * M_PI)) * 2 * M_PI <= a1 - psi) hi = c;
  if (std::ceil((a0 - psi - M_PI) / (2 * M_PI)) * 2 * M_PI <= a1 - psi - M_PI) lo = -c;
}

// Heights [h0, h1] above the tip of the tool's discs that can meet the stock's box.
bool heights_in_stock(const DexelStock& stock, const EndMill& tool, const ToolPose& pose, double& h0, double& h1) {
  h0 = 0, h1 = tool.flute_length;
  for (int k = 0; k < 3; ++k) {
    const double e = tool.radius * std::sqrt(std::max(0.0, 1 - pose.axis[k] * pose.axis[k]));
    const double lo = stock.lower()[k] - e - pose.tip[k], hi = stock.upper()[k] + e - pose.tip[k];
    const double wk = pose.axis[k];
    if (std::abs(wk) < 1e-12) {
      if (lo > 0 || hi < 0) return false;
      continue;
    }
    double a = lo / wk, b = hi / wk;
    if (a > b) std::swap(a, b);
    h0 = std::max(h0, a), h1 = std::min(h1, b);
  }
  return h0 < h1;
}

void general_remove(DexelStock& stock, const DexelCutter& cutter, double theta0, const ToolPose& pose0,
                    double theta1, const ToolPose& pose1, double max_angle_step, double overlap) {
  const double kappa = cutter.lag_per_height, dir = cutter.teeth.direction;
  const int steps = std::max(1, int(std::ceil(std::abs(theta1 - theta0) / max_angle_step)));
  const double delta = (theta1 - theta0) / steps, span = std::abs(delta) + overlap;
  const Vector3d& cell = stock.cell();
  const double tol = stock.tolerance();
  const double max_slab_lag = 10 * M_PI / 180;  // the sector boxes of a helical tooth, slab by slab
  for (int s = 0; s < steps; ++s) {
    const double ts = theta0 + s * delta, f = double(s + 1) / steps;
    ToolPose pose;
    pose.tip = pose0.tip + (pose1.tip - pose0.tip) * f;
    pose.axis = (pose0.axis + (pose1.axis - pose0.axis) * f).normalized();
    const Vector3d& w = pose.axis;
    Vector3d e1, e2;
    tool_frame(w, e1, e2);
    double h0, h1;
    if (!heights_in_stock(stock, cutter.shape, pose, h0, h1)) continue;
    const int slabs = std::max(1, int(std::ceil((h1 - h0) * kappa / max_slab_lag)));
    for (int j = 0; j < cutter.teeth.teeth; ++j) {
      const double tau = cutter.teeth.tooth_angle[size_t(j)];
      const double A = dir > 0 ? ts - overlap + tau : -(ts + delta + tau), sigma = dir > 0 ? -1.0 : 1.0;
      for (int sl = 0; sl < slabs; ++sl) {
        const double hA = h0 + (h1 - h0) * sl / slabs, hB = h0 + (h1 - h0) * (sl + 1) / slabs;
        const double a0 = A + sigma * kappa * hA, a1 = A + sigma * kappa * hB;
        const double a_lo = std::min(a0, a1), a_hi = std::max(a0, a1) + span;
        const double rmax = profile_radius(cutter.shape, hB);
        Vector3d blo, bhi;
        for (int k = 0; k < 3; ++k) {
          double clo, chi;
          cosine_range(std::hypot(e1[k], e2[k]), std::atan2(e2[k], e1[k]), a_lo, a_hi, clo, chi);
          blo[k] = pose.tip[k] + std::min(hA * w[k], hB * w[k]) + rmax * std::min(0.0, clo);
          bhi[k] = pose.tip[k] + std::max(hA * w[k], hB * w[k]) + rmax * std::max(0.0, chi);
        }
        for (int k = 0; k < 3; ++k) {
          const DexelGrid& g = stock.grid(k);
          auto range = [&](int axis, int& i0, int& i1) {
            i0 = std::max(0, int(std::ceil((blo[axis] - stock.lower()[axis]) / cell[axis] - 0.5)));
            i1 = std::min(stock.cells(axis) - 1, int(std::floor((bhi[axis] - stock.lower()[axis]) / cell[axis] - 0.5)));
          };
          int iu0, iu1, iv0, iv1;
          range(g.u, iu0, iu1);
          range(g.v, iv0, iv1);
          for (int iv = iv0; iv <= iv1; ++iv)
            for (int iu = iu0; iu <= iu1; ++iu) {
              const size_t idx = size_t(iu) + size_t(g.nu) * iv;
              if (g.top[idx] <= blo[k] + tol || g.bottom[idx] >= bhi[k] - tol) continue;
              const Vector3d o = line_origin(stock, g, iu, iv);
              // the slab's heights first (cheap), then the tool's solid: the same intersection
              double t0 = blo[k], t1 = bhi[k];
              const Vector3d q0 = o - pose.tip;
              const double qw = q0.dot(w);
              if (std::abs(w[k]) < 1e-12) {
                if (qw < hA || qw > hB) continue;
              } else {
                double a = (hA - qw) / w[k], b = (hB - qw) / w[k];
                if (a > b) std::swap(a, b);
                t0 = std::max(t0, a), t1 = std::min(t1, b);
              }
              if (g.top[idx] <= t0 + tol || g.bottom[idx] >= t1 - tol) continue;
              double s0, s1;
              if (!line_interval(cutter.shape, pose, o, k, s0, s1)) continue;
              t0 = std::max(t0, s0), t1 = std::min(t1, s1);
              // a piece shorter than the tolerance or without material: cut_line would leave it
              if (!(t1 - t0 >= tol) || g.top[idx] <= t0 + tol || g.bottom[idx] >= t1 - tol) continue;
              helicoid_clip(q0, k, w, e1, e2, A, sigma * kappa, span, t0, t1,
                            [&](double c0, double c1) { stock.cut_line(k, iu, iv, c0, c1); });
            }
        }
      }
    }
  }
}

// The chip at the edge point P (outward normal n): on the four lines around P of the grid whose
// lines run closest to n, the material inside the tool adjacent to where each enters it on P's
// side (at most `cap` / |n_k|; none where it runs on past twice that), bilinear, projected on n.
// `engaged`: the same interpolation of each line's edge ramp (0 to 1 over the first `ramp` of
// chip), so that an element a surface crosses carries the edge force of its part in the cut.
double read_chip(const DexelStock& stock, const EndMill& shape, const ToolPose& pose, const Vector3d& P,
                 const Vector3d& n, double cap, double ramp, double& engaged) {
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(n[i]) > std::abs(n[k])) k = i;
  const DexelGrid& g = stock.grid(k);
  const double nk = std::abs(n[k]), tol = stock.tolerance(), max_len = cap / nk;
  const double fu = (P[g.u] - stock.lower()[g.u]) / stock.cell()[g.u] - 0.5;
  const double fv = (P[g.v] - stock.lower()[g.v]) / stock.cell()[g.v] - 0.5;
  const int iu0 = int(std::floor(fu)), iv0 = int(std::floor(fv));
  const double wu = fu - iu0, wv = fv - iv0;
  double chip = 0;
  engaged = 0;
  for (int b = 0; b < 2; ++b)
    for (int a = 0; a < 2; ++a) {
      const int iu = iu0 + a, iv = iv0 + b;
      if (iu < 0 || iv < 0 || iu >= g.nu || iv >= g.nv) continue;
      const size_t idx = size_t(iu) + size_t(g.nu) * iv;
      if (g.line[idx].empty()) continue;
      double t0, t1;
      if (!line_interval(shape, pose, line_origin(stock, g, iu, iv), k, t0, t1)) continue;
      if (g.top[idx] <= t0 + tol || g.bottom[idx] >= t1 - tol) continue;
      double len = 0;
      for (const Segment& sgm : g.line[idx]) {
        if (n[k] < 0) {
          if (sgm.lo <= t0 + tol && sgm.hi > t0) len = std::min(sgm.hi, t1) - t0;
        } else if (sgm.lo < t1 && sgm.hi >= t1 - tol) {
          len = t1 - std::max(sgm.lo, t0);
        }
      }
      // material running on past twice the cap is the other edge's chip seen edge-on: none of this one's
      if (len > 2 * max_len) continue;
      const double c = std::min(len, max_len) * nk;
      if (!(c > tol)) continue;
      const double wgt = (a ? wu : 1 - wu) * (b ? wv : 1 - wv), x = c / ramp;
      chip += wgt * c;
      engaged += wgt * (x < 1 ? x * (4 - 3 * x) : 1.0);
    }
  return chip;
}
}  // namespace

DexelCutter make_dexel_cutter(const EndMill& shape, const milling::ToolGeometry& geometry, bool centre_cutting) {
  if (geometry.runout_offset != 0) throw UserError("the cut on the dexel stock does not model runout yet");
  if (shape.shape == EndShape::ball && !centre_cutting)
    throw UserError("a ball end mill's edge runs to its centre: it cannot be without centre cutting");
  DexelCutter c;
  c.shape = shape;
  c.centre_cutting = centre_cutting;
  c.teeth = milling::make_tool(geometry, shape.flute_length, shape.flute_length);
  if (std::abs(c.teeth.radius - shape.radius) > 1e-12 * shape.radius)
    throw UserError("the tool's diameter and its solid's radius differ");
  c.lag_per_height = std::tan(geometry.helix_angle) / shape.radius;
  return c;
}

void remove_swept_by_teeth(DexelStock& stock, const DexelCutter& cutter, double theta0, const Vector3d& tip0,
                           double theta1, const Vector3d& tip1, double max_angle_step, double overlap) {
  if (cutter.shape.shape != EndShape::flat) {
    ToolPose p0, p1;
    p0.tip = tip0, p1.tip = tip1;
    general_remove(stock, cutter, theta0, p0, theta1, p1, max_angle_step, overlap);
    return;
  }
  const double R = cutter.shape.radius, L = cutter.shape.flute_length, kappa = cutter.lag_per_height;
  const double dir = cutter.teeth.direction;
  const int steps = std::max(1, int(std::ceil(std::abs(theta1 - theta0) / max_angle_step)));
  const double delta = (theta1 - theta0) / steps, span = std::abs(delta) + overlap;
  const Vector3d& lo = stock.lower();
  const Vector3d& hi = stock.upper();
  const Vector3d& cell = stock.cell();
  const DexelGrid &gx = stock.grid(0), &gy = stock.grid(1), &gz = stock.grid(2);
  const double tol = stock.tolerance();
  const int teeth = cutter.teeth.teeth;
  auto index_range = [&](int axis, double a, double b, int& i0, int& i1) {
    i0 = std::max(0, ceil_int((a - lo[axis]) / cell[axis] - 0.5));
    i1 = std::min(stock.cells(axis) - 1, floor_int((b - lo[axis]) / cell[axis] - 0.5));
  };
  // What each sub-step s and tooth j sweeps: the tip, the tool's heights in the stock, the disc's
  // chord on each x and y line (half-width, negative off the disc; shared by the rows and the
  // teeth), the sector's box over those heights.
  struct Sub {
    Vector3d tip;
    Vector2d c;
    double h0, h1;
    int cx0, cx1, cy0, cy1;
    bool cuts;
  };
  struct Sector {
    double A, a_lo, a_hi;
    Vector2d blo, bhi;
    int ix0, ix1, iy0, iy1, iz0, iz1;
  };
  thread_local std::vector<Sub> sub;  // grown once: nothing allocated a step
  thread_local std::vector<Sector> sector;
  thread_local std::vector<double> chord_x, chord_y;
  thread_local std::vector<size_t> chord_x0, chord_y0;
  sub.resize(size_t(steps)), sector.resize(size_t(steps) * size_t(teeth));
  chord_x0.resize(size_t(steps)), chord_y0.resize(size_t(steps));
  chord_x.clear(), chord_y.clear();
  const double sigma = dir > 0 ? -1.0 : 1.0;
  for (int s = 0; s < steps; ++s) {
    Sub& b = sub[size_t(s)];
    const double ts = theta0 + s * delta;
    b.tip = tip0 + (tip1 - tip0) * (double(s + 1) / steps);
    b.c = b.tip.head<2>();
    const Vector2d& c = b.c;
    b.h0 = std::max(0.0, lo.z() - b.tip.z()), b.h1 = std::min(L, hi.z() - b.tip.z());
    index_range(0, c.x() - R, c.x() + R, b.cx0, b.cx1);
    index_range(1, c.y() - R, c.y() + R, b.cy0, b.cy1);
    b.cx0 = std::max(0, b.cx0 - 1), b.cx1 = std::min(stock.cells(0) - 1, b.cx1 + 1);
    b.cy0 = std::max(0, b.cy0 - 1), b.cy1 = std::min(stock.cells(1) - 1, b.cy1 + 1);
    b.cuts = b.h0 <= b.h1 && b.cx0 <= b.cx1 && b.cy0 <= b.cy1;
    if (!b.cuts) continue;
    chord_x0[size_t(s)] = chord_x.size(), chord_y0[size_t(s)] = chord_y.size();
    for (int ix = b.cx0; ix <= b.cx1; ++ix) {
      const double dx = stock.centre(0, ix) - c.x();
      chord_x.push_back(std::abs(dx) > R ? -1.0 : std::sqrt(R * R - dx * dx));
    }
    for (int iy = b.cy0; iy <= b.cy1; ++iy) {
      const double dy = stock.centre(1, iy) - c.y();
      chord_y.push_back(std::abs(dy) > R ? -1.0 : std::sqrt(R * R - dy * dy));
    }
    for (int j = 0; j < teeth; ++j) {
      Sector& w = sector[size_t(s) * size_t(teeth) + size_t(j)];
      // the arc swept at height h runs counter-clockwise from A + sigma kappa h over `span`
      const double tau = cutter.teeth.tooth_angle[size_t(j)];
      w.A = dir > 0 ? ts - overlap + tau : -(ts + delta + tau);
      const double a0 = w.A + sigma * kappa * b.h0, a1 = w.A + sigma * kappa * b.h1;
      w.a_lo = std::min(a0, a1), w.a_hi = std::max(a0, a1) + span;
      Vector2d blo = c, bhi = c;
      if (w.a_hi - w.a_lo >= M_PI) {
        blo -= Vector2d(R, R), bhi += Vector2d(R, R);
      } else {
        for (double a : {w.a_lo, w.a_hi}) {
          const Vector2d p = c + R * Vector2d(std::cos(a), std::sin(a));
          blo = blo.cwiseMin(p), bhi = bhi.cwiseMax(p);
        }
        for (int q = int(std::ceil(w.a_lo / (M_PI / 2))); q * (M_PI / 2) <= w.a_hi; ++q) {
          const double a = q * (M_PI / 2);
          const Vector2d p = c + R * Vector2d(std::cos(a), std::sin(a));
          blo = blo.cwiseMin(p), bhi = bhi.cwiseMax(p);
        }
      }
      w.blo = blo, w.bhi = bhi;
      index_range(0, blo.x(), bhi.x(), w.ix0, w.ix1);
      index_range(1, blo.y(), bhi.y(), w.iy0, w.iy1);
      index_range(2, b.tip.z() + b.h0, b.tip.z() + b.h1, w.iz0, w.iz1);
      w.ix0 = std::max(w.ix0, b.cx0), w.ix1 = std::min(w.ix1, b.cx1);
      w.iy0 = std::max(w.iy0, b.cy0), w.iy1 = std::min(w.iy1, b.cy1);
    }
  }
  // x lines (u = y, v = z) and y lines (u = z, v = x): planar wedges at their height. A tooth's
  // sub-steps are taken together, line by line (each line's cuts in the sub-steps' order; lines
  // do not interact), and a row visits only the lines one of its sectors (2 deg wide, not the
  // helix's whole box) crosses, one line of margin each side: the others' clips are empty.
  struct RowWedge {
    RowClip xa, xb, ya, yb;
    int ry0, ry1, rx0, rx1;
  };
  constexpr int max_batch = 16;
  RowWedge row[max_batch];
  for (int j = 0; j < teeth; ++j)
    for (int s_begin = 0; s_begin < steps; s_begin += max_batch) {
      const int s_end = std::min(steps, s_begin + max_batch);
      int iz_lo = std::numeric_limits<int>::max(), iz_hi = -1;
      for (int s = s_begin; s < s_end; ++s)
        if (sub[size_t(s)].cuts) {
          const Sector& w = sector[size_t(s) * size_t(teeth) + size_t(j)];
          iz_lo = std::min(iz_lo, w.iz0), iz_hi = std::max(iz_hi, w.iz1);
        }
      for (int iz = iz_lo; iz <= iz_hi; ++iz) {
        const double z = stock.centre(2, iz);
        int uy0 = std::numeric_limits<int>::max(), uy1 = -1, ux0 = uy0, ux1 = -1;
        for (int s = s_begin; s < s_end; ++s) {
          RowWedge& r = row[s - s_begin];
          r.ry0 = r.rx0 = 0, r.ry1 = r.rx1 = -1;
          const Sub& b = sub[size_t(s)];
          if (!b.cuts) continue;
          const Sector& w = sector[size_t(s) * size_t(teeth) + size_t(j)];
          const double h = z - b.tip.z();
          if (iz < w.iz0 || iz > w.iz1 || h < 0 || h > L) continue;
          const double a = w.A + sigma * kappa * h;
          const Vector2d da(std::cos(a), std::sin(a)), db(std::cos(a + span), std::sin(a + span));
          Vector2d slo, shi;
          sector_box(b.c, R, a, span, da, db, slo, shi);
          index_range(1, slo.y(), shi.y(), r.ry0, r.ry1);
          index_range(0, slo.x(), shi.x(), r.rx0, r.rx1);
          r.ry0 = std::max(w.iy0, r.ry0 - 1), r.ry1 = std::min(w.iy1, r.ry1 + 1);
          r.rx0 = std::max(w.ix0, r.rx0 - 1), r.rx1 = std::min(w.ix1, r.rx1 + 1);
          // the wedge's two edges on a line at offset d from c across it: a bound c + d * ratio
          // on the line's coordinate (wedge_clip's half-planes, the row's division hoisted); on
          // the y lines the axes swap and so do the edges' sides
          r.xa = RowClip::of(da.x(), da.y(), true), r.xb = RowClip::of(db.x(), db.y(), false);
          r.ya = RowClip::of(da.y(), da.x(), false), r.yb = RowClip::of(db.y(), db.x(), true);
          if (r.ry0 <= r.ry1) uy0 = std::min(uy0, r.ry0), uy1 = std::max(uy1, r.ry1);
          if (r.rx0 <= r.rx1) ux0 = std::min(ux0, r.rx0), ux1 = std::max(ux1, r.rx1);
        }
        // each line's pieces of the tooth's sub-steps; when the hull of them meets no material
        // (every piece would leave the line as it is) the line is skipped with one look
        double p0[max_batch], p1[max_batch];
        auto cut_pieces = [&](int axis, int iu, int iv, int np, double lo_hull, double hi_hull) {
          const DexelGrid& g = stock.grid(axis);
          if (np == 0 || leaves_unchanged(g.line[size_t(iu) + size_t(g.nu) * iv], lo_hull, hi_hull, tol)) return;
          for (int i = 0; i < np; ++i) stock.cut_line(axis, iu, iv, p0[i], p1[i]);
        };
        for (int iy = uy0; iy <= uy1; ++iy) {
          const size_t idx = size_t(iy) + size_t(gx.nu) * iz;
          int np = 0;
          double lo_hull = std::numeric_limits<double>::infinity(), hi_hull = -lo_hull;
          for (int s = s_begin; s < s_end; ++s) {
            const RowWedge& r = row[s - s_begin];
            if (iy < r.ry0 || iy > r.ry1) continue;
            const Sub& b = sub[size_t(s)];
            const Sector& w = sector[size_t(s) * size_t(teeth) + size_t(j)];
            const double cw = chord_y[chord_y0[size_t(s)] + size_t(iy - b.cy0)];
            if (!(cw >= 0)) continue;
            const double dy = stock.centre(1, iy) - b.c.y();
            double t0 = std::max(b.c.x() - cw, w.blo.x()), t1 = std::min(b.c.x() + cw, w.bhi.x());
            // no material on the chord within the sector's box, or on the clipped piece:
            // cut_line would leave the line as it is
            if (gx.top[idx] <= t0 + tol || gx.bottom[idx] >= t1 - tol) continue;
            if (!r.xa.clip(b.c.x(), dy, t0, t1) || !r.xb.clip(b.c.x(), dy, t0, t1) || !(t1 - t0 >= tol)) continue;
            if (gx.top[idx] <= t0 + tol || gx.bottom[idx] >= t1 - tol) continue;
            p0[np] = t0, p1[np++] = t1;
            lo_hull = std::min(lo_hull, t0), hi_hull = std::max(hi_hull, t1);
          }
          cut_pieces(0, iy, iz, np, lo_hull, hi_hull);
        }
        for (int ix = ux0; ix <= ux1; ++ix) {
          const size_t idx = size_t(iz) + size_t(gy.nu) * ix;
          int np = 0;
          double lo_hull = std::numeric_limits<double>::infinity(), hi_hull = -lo_hull;
          for (int s = s_begin; s < s_end; ++s) {
            const RowWedge& r = row[s - s_begin];
            if (ix < r.rx0 || ix > r.rx1) continue;
            const Sub& b = sub[size_t(s)];
            const Sector& w = sector[size_t(s) * size_t(teeth) + size_t(j)];
            const double cw = chord_x[chord_x0[size_t(s)] + size_t(ix - b.cx0)];
            if (!(cw >= 0)) continue;
            const double dx = stock.centre(0, ix) - b.c.x();
            double t0 = std::max(b.c.y() - cw, w.blo.y()), t1 = std::min(b.c.y() + cw, w.bhi.y());
            if (gy.top[idx] <= t0 + tol || gy.bottom[idx] >= t1 - tol) continue;
            if (!r.ya.clip(b.c.y(), dx, t0, t1) || !r.yb.clip(b.c.y(), dx, t0, t1) || !(t1 - t0 >= tol)) continue;
            if (gy.top[idx] <= t0 + tol || gy.bottom[idx] >= t1 - tol) continue;
            p0[np] = t0, p1[np++] = t1;
            lo_hull = std::min(lo_hull, t0), hi_hull = std::max(hi_hull, t1);
          }
          cut_pieces(1, iz, ix, np, lo_hull, hi_hull);
        }
      }
    }
  // z lines: at a fixed angle the helical edge passes over a range of heights. A row of them
  // visits only the columns inside the sector of all heights' arcs (one of margin each side).
  for (int s = 0; s < steps; ++s) {
    const Sub& b = sub[size_t(s)];
    if (!b.cuts) continue;
    const Vector2d& c = b.c;
    const Vector3d& tip = b.tip;
    const double h0 = b.h0, h1 = b.h1;
    for (int j = 0; j < teeth; ++j) {
      const Sector& w = sector[size_t(s) * size_t(teeth) + size_t(j)];
      const double A = w.A;
      const bool narrow = w.a_hi - w.a_lo < M_PI;
      const RowClip zlo = RowClip::of(std::cos(w.a_lo), std::sin(w.a_lo), true);
      const RowClip zhi = RowClip::of(std::cos(w.a_hi), std::sin(w.a_hi), false);
      for (int iy = w.iy0; iy <= w.iy1; ++iy) {
        int jx0 = w.ix0, jx1 = w.ix1;
        if (narrow) {
          const double cw = chord_y[chord_y0[size_t(s)] + size_t(iy - b.cy0)];
          if (!(cw >= 0)) continue;
          double t0 = c.x() - cw, t1 = c.x() + cw;
          const double dy = stock.centre(1, iy) - c.y();
          if (!zlo.clip(c.x(), dy, t0, t1) || !zhi.clip(c.x(), dy, t0, t1)) continue;
          index_range(0, t0, t1, jx0, jx1);
          jx0 = std::max(w.ix0, jx0 - 1), jx1 = std::min(w.ix1, jx1 + 1);
        }
        for (int ix = jx0; ix <= jx1; ++ix) {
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
}

Eigen::Vector3d dexel_cutting_force(const DexelStock& stock, const DexelCutter& cutter, const milling::CuttingLaw& law,
                                    double theta, const Vector3d& tip, DexelChips& chips) {
  if (cutter.shape.shape != EndShape::flat) {
    ToolPose pose;
    pose.tip = tip;
    return dexel_cutting_force(stock, cutter, law, theta, pose, chips);
  }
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

void remove_swept_by_teeth(DexelStock& stock, const DexelCutter& cutter, double theta0, const ToolPose& pose0,
                           double theta1, const ToolPose& pose1, double max_angle_step, double overlap) {
  const bool vertical = pose0.axis == Vector3d::UnitZ() && pose1.axis == Vector3d::UnitZ();
  if (vertical && cutter.shape.shape == EndShape::flat)  // the row-aligned sweep: the same wedges, faster
    remove_swept_by_teeth(stock, cutter, theta0, pose0.tip, theta1, pose1.tip, max_angle_step, overlap);
  else
    general_remove(stock, cutter, theta0, pose0, theta1, pose1, max_angle_step, overlap);
}

Eigen::Vector3d dexel_cutting_force(const DexelStock& stock, const DexelCutter& cutter, const milling::CuttingLaw& law,
                                    double theta, const ToolPose& pose, DexelChips& chips) {
  const double size = stock.cell().minCoeff();
  if (chips.elements.empty() || chips.element_size != size) {
    chips.elements = edge_elements(cutter, size);
    chips.element_size = size;
  }
  const int teeth = cutter.teeth.teeth, ne = int(chips.elements.size());
  if (chips.chip.rows() != teeth || chips.chip.cols() != ne) chips.chip.resize(teeth, ne);
  chips.chip.setZero();
  const Vector3d& w = pose.axis;
  Vector3d e1, e2;
  tool_frame(w, e1, e2);
  const double R = cutter.shape.radius;
  const bool flat = cutter.shape.shape == EndShape::flat;
  const Vector3d &lo = stock.lower(), &hi = stock.upper(), &cell = stock.cell();
  Vector3d force = Vector3d::Zero();
  for (int i = 0; i < ne; ++i) {
    const EdgeElement& e = chips.elements[size_t(i)];
    // the element's ring against the stock's box (a cell's margin)
    const Vector3d c = pose.tip + e.h * w;
    bool outside = false;
    for (int k = 0; k < 3 && !outside; ++k) {
      const double ext = e.r * std::sqrt(std::max(0.0, 1 - w[k] * w[k]));
      outside = c[k] - ext > hi[k] + cell[k] || c[k] + ext < lo[k] - cell[k];
    }
    if (outside) continue;
    // a flat end mill's sharp corner: material nearer the flank than the end face is the flank's
    // chip and the reverse (the chip read along a line is split at the corner's bisector)
    // chip and the reverse (the chip read along a line is split at the corner's bisector); the end
    // edge is read no nearer the rim than two cells, where the lines would meet the flank's chip
    const double r_read = flat && e.part == 0 && R > 2 * size ? std::min(e.r, R - 2 * size) : e.r;
    const double cap = !flat ? std::numeric_limits<double>::infinity() : e.part == 0 ? R - r_read : e.h;
    const double dS = law.edge_per == milling::EdgeMeasure::edge_length ? e.dS : e.db;
    const double sk = std::sin(e.kappa), ck = std::cos(e.kappa);
    for (int j = 0; j < teeth; ++j) {
      const double phi = edge_angle(cutter, j, e.h, theta);
      const Vector3d u = std::cos(phi) * e1 + std::sin(phi) * e2;
      const Vector3d n = sk * u - ck * w;
      double ramp;
      const double chip = read_chip(stock, cutter.shape, pose, c + r_read * u, n, cap, law.edge_ramp, ramp);
      chips.chip(j, i) = chip;
      if (!(chip > 0)) continue;
      const double Ft = law.Kte * dS * ramp + law.Ktc * chip * e.db;
      const double Fr = law.Kre * dS * ramp + law.Krc * chip * e.db;
      const double Fa = law.Kae * dS * ramp + law.Kac * chip * e.db;
      const Vector3d t = cutter.teeth.direction * w.cross(u);
      const Vector3d b = ck * u + sk * w;
      force += -Ft * t - Fr * n + Fa * b;
    }
  }
  return force;
}

bool needs_centre_cutting(const DexelStock& stock, const DexelCutter& cutter, const ToolPose& pose) {
  double engaged;
  return read_chip(stock, cutter.shape, pose, pose.tip, -pose.axis, std::numeric_limits<double>::infinity(), 1e-6,
                   engaged) > 10 * stock.tolerance();
}

}  // namespace robomill::stock
