#include "stock/dexel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.hpp"

namespace robomill::stock {
namespace {
using Eigen::Vector2d;
using Eigen::Vector3d;

int cell_count(double size, double resolution) {
  return std::max(1, int(std::ceil(size / resolution - 1e-9)));
}

void refresh_extent(DexelGrid& g, size_t idx) {
  const auto& s = g.line[idx];
  if (s.empty()) {
    g.bottom[idx] = std::numeric_limits<double>::infinity();
    g.top[idx] = -std::numeric_limits<double>::infinity();
  } else {
    g.bottom[idx] = s.front().lo;
    g.top[idx] = s.back().hi;
  }
}
// The interval of the row {(u, v0)} within distance r of the segment a-b (a stadium): the hull
// of its two discs' chords and of the band between them.
bool stadium_row(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double r, double v0, double& lo, double& hi) {
  lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& c : {a, b}) {
    const double dv = v0 - c.y();
    if (std::abs(dv) <= r) {
      const double w = std::sqrt(r * r - dv * dv);
      lo = std::min(lo, c.x() - w), hi = std::max(hi, c.x() + w);
    }
  }
  const Eigen::Vector2d d = b - a;
  const double len = d.norm();
  if (len > 1e-15) {
    const Eigen::Vector2d n(-d.y() / len, d.x() / len);
    double blo = -std::numeric_limits<double>::infinity(), bhi = -blo;
    // c0 + (u - a.x) * c1 in [m0, m1]
    auto clip = [&](double c1, double c0, double m0, double m1) {
      if (std::abs(c1) < 1e-300) {
        if (c0 < m0 || c0 > m1) blo = 1, bhi = 0;
        return;
      }
      double x0 = a.x() + (m0 - c0) / c1, x1 = a.x() + (m1 - c0) / c1;
      if (x0 > x1) std::swap(x0, x1);
      blo = std::max(blo, x0), bhi = std::min(bhi, x1);
    };
    clip(d.x(), (v0 - a.y()) * d.y(), 0, len * len);
    clip(n.x(), (v0 - a.y()) * n.y(), -r, r);
    if (blo <= bhi) lo = std::min(lo, blo), hi = std::max(hi, bhi);
  }
  return lo <= hi;
}
}  // namespace

std::vector<Segment> polygon_intervals(const std::vector<Vector2d>& polygon, int along, double value) {
  const int c = 1 - along;  // the coordinate fixed by the line
  std::vector<double> cuts;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vector2d& a = polygon[i];
    const Vector2d& b = polygon[(i + 1) % polygon.size()];
    if ((a[c] <= value) == (b[c] <= value)) continue;  // half-open: a vertex on the line counts once
    cuts.push_back(a[along] + (value - a[c]) / (b[c] - a[c]) * (b[along] - a[along]));
  }
  std::sort(cuts.begin(), cuts.end());
  std::vector<Segment> out;
  for (size_t i = 0; i + 1 < cuts.size(); i += 2)
    if (cuts[i + 1] > cuts[i]) out.push_back({cuts[i], cuts[i + 1]});
  return out;
}

void DexelStock::check_size(const Vector3d& size, double resolution) {
  if (!(resolution > 0) || !std::isfinite(resolution)) throw UserError("the stock's resolution must be positive");
  double n[3];
  for (int k = 0; k < 3; ++k) n[k] = std::ceil(size[k] / resolution);
  const double lines = n[0] * n[1] + n[1] * n[2] + n[2] * n[0];
  if (!(lines <= max_lines)) {
    char text[300];
    std::snprintf(text, sizeof text,
                  "the dexel stock of %.4g x %.4g x %.4g m at a resolution of %.3g m would have %.3g lines, more than "
                  "%.3g (about 3 GB): choose a coarser resolution",
                  size[0], size[1], size[2], resolution, lines, max_lines);
    throw UserError(text);
  }
}

DexelStock::DexelStock(const std::vector<Vector2d>& polygon, double z_bottom, double z_top, double resolution)
    : DexelStock(polygon, z_bottom, z_top, Vector3d::Constant(resolution)) {}

DexelStock::DexelStock(const std::vector<Vector2d>& polygon, double z_bottom, double z_top, const Vector3d& resolution) {
  if (polygon.size() < 3) throw UserError("the stock's polygon needs at least 3 points");
  if (!(z_top > z_bottom) || !std::isfinite(z_top) || !std::isfinite(z_bottom))
    throw UserError("the stock's top must be above its bottom");
  Vector2d plo = polygon[0], phi = polygon[0];
  for (const auto& p : polygon) {
    if (!p.allFinite()) throw UserError("the stock's polygon has a non-finite point");
    plo = plo.cwiseMin(p), phi = phi.cwiseMax(p);
  }
  lo_ = Vector3d(plo.x(), plo.y(), z_bottom);
  hi_ = Vector3d(phi.x(), phi.y(), z_top);
  if (!((hi_ - lo_).head<2>().minCoeff() > 0)) throw UserError("the stock's polygon has zero area");
  if (!(resolution.minCoeff() > 0) || !resolution.allFinite()) throw UserError("the stock's resolution must be positive");
  check_size((hi_ - lo_).cwiseQuotient(resolution) * resolution.minCoeff(), resolution.minCoeff());
  for (int k = 0; k < 3; ++k) {
    n_[k] = cell_count(hi_[k] - lo_[k], resolution[k]);
    cell_[k] = (hi_[k] - lo_[k]) / n_[k];
  }
  tolerance_ = 1e-4 * cell_.minCoeff();
  for (int k = 0; k < 3; ++k) {
    DexelGrid& g = grid_[k];
    g.axis = k, g.u = (k + 1) % 3, g.v = (k + 2) % 3;
    g.nu = n_[g.u], g.nv = n_[g.v];
    const size_t count = size_t(g.nu) * size_t(g.nv);
    g.line.resize(count);
    g.bottom.resize(count);
    g.top.resize(count);
  }
  // z lines: inside the polygon, the full height; x lines at (y, z): the polygon's x intervals at
  // y; y lines at (z, x): its y intervals at x.
  for (int iy = 0; iy < n_[1]; ++iy) {
    const auto xs = polygon_intervals(polygon, 0, centre(1, iy));
    for (int ix = 0; ix < n_[0]; ++ix) {
      const double x = centre(0, ix);
      for (const auto& s : xs)
        if (x >= s.lo && x < s.hi) grid_[2].line[size_t(ix) + size_t(n_[0]) * iy].push_back({z_bottom, z_top});
    }
    for (int iz = 0; iz < n_[2]; ++iz) grid_[0].line[size_t(iy) + size_t(n_[1]) * iz] = xs;
  }
  for (int ix = 0; ix < n_[0]; ++ix) {
    const auto ys = polygon_intervals(polygon, 1, centre(0, ix));
    for (int iz = 0; iz < n_[2]; ++iz) grid_[1].line[size_t(iz) + size_t(n_[2]) * ix] = ys;
  }
  for (auto& g : grid_) {
    for (size_t i = 0; i < g.line.size(); ++i) refresh_extent(g, i);
    g.tiles_u = (g.nu + tile - 1) / tile, g.tiles_v = (g.nv + tile - 1) / tile;
    const size_t tiles = size_t(g.tiles_u) * size_t(g.tiles_v);
    g.tile_top.resize(tiles), g.tile_bottom.resize(tiles), g.tile_dirty.assign(tiles, 0);
    for (size_t t = 0; t < tiles; ++t) refresh_tile(g, t);
  }
  initial_volume_ = volume(2);
  if (!(initial_volume_ > 0)) throw UserError("the stock holds no material at this resolution");
}

double DexelStock::volume(int axis) const {
  const DexelGrid& g = grid_[axis];
  double length = 0;
  for (const auto& l : g.line)
    for (const auto& s : l) length += s.hi - s.lo;
  return length * cell_[g.u] * cell_[g.v];
}

double DexelStock::height(int ix, int iy) const {
  const auto& l = grid_[2].line[size_t(ix) + size_t(n_[0]) * iy];
  return l.empty() ? std::nan("") : l.back().hi;
}

bool subtract_interval(std::vector<Segment>& s, double t0, double t1, double tol) {
  bool changed = false;
  for (size_t i = 0; i < s.size();) {
    Segment& g = s[i];
    if (g.hi <= t0 + tol) {
      ++i;
      continue;
    }
    if (g.lo >= t1 - tol) break;
    if (std::min(g.hi, t1) - std::max(g.lo, t0) < tol) {  // a graze: leave it
      ++i;
      continue;
    }
    changed = true;
    const bool keep_low = t0 - g.lo >= tol, keep_high = g.hi - t1 >= tol;
    if (keep_low && keep_high) {
      const double hi = g.hi;
      g.hi = t0;
      s.insert(s.begin() + long(i) + 1, Segment{t1, hi});
      return true;
    }
    if (keep_low) {
      g.hi = t0;
      ++i;
    } else if (keep_high) {
      g.lo = t1;
      ++i;
    } else {
      s.erase(s.begin() + long(i));
    }
  }
  return changed;
}

void DexelStock::remove(const EndMill& tool, const ToolPose& pose) {
  // The part of the axis whose cross-sections can meet the box: the rest of
  // a long flute is out of the material.
  double h0 = 0, h1 = tool.flute_length;
  for (int k = 0; k < 3; ++k) {
    const double w = pose.axis[k], p = pose.tip[k];
    // the tool's cross-section about an axis point reaches R sqrt(1 - w_k^2) along axis k
    const double e = tool.radius * std::sqrt(std::max(0.0, 1 - w * w)), m0 = lo_[k] - e, m1 = hi_[k] + e;
    if (std::abs(w) < 1e-15) {
      if (p < m0 || p > m1) return;
      continue;
    }
    double a = (m0 - p) / w, b = (m1 - p) / w;
    if (a > b) std::swap(a, b);
    h0 = std::max(h0, a), h1 = std::min(h1, b);
  }
  if (h0 > h1) return;
  for (int k = 0; k < 3; ++k) {  // tiles the tooth sweeps changed (stale tiles only skip less)
    for (size_t t : stale_[k]) refresh_tile(grid_[k], t);
    stale_[k].clear();
  }
  const Vector3d A3 = pose.tip + h0 * pose.axis, B3 = pose.tip + h1 * pose.axis;
  Vector3d blo, bhi;
  for (int k = 0; k < 3; ++k) {
    const double e = tool.radius * std::sqrt(std::max(0.0, 1 - pose.axis[k] * pose.axis[k]));
    blo[k] = std::min(A3[k], B3[k]) - e, bhi[k] = std::max(A3[k], B3[k]) + e;
  }
  for (int k = 0; k < 3; ++k) {
    DexelGrid& g = grid_[k];
    const int u = g.u, v = g.v;
    auto first = [&](int a) { return std::max(0, int(std::ceil((blo[a] - lo_[a]) / cell_[a] - 0.5))); };
    auto last = [&](int a) { return std::min(n_[a] - 1, int(std::floor((bhi[a] - lo_[a]) / cell_[a] - 0.5))); };
    const int iv0 = first(v), iv1 = last(v);
    const double skip_top = blo[k] + tolerance_, skip_bottom = bhi[k] - tolerance_;
    // the tool lies in the capsule about its axis: each row meets its outline (along this
    // grid's axis) in one interval
    const Eigen::Vector2d A(A3[u], A3[v]), B(B3[u], B3[v]);
    Vector3d o = Vector3d::Zero();
    for (int iv = iv0; iv <= iv1; ++iv) {
      o[v] = centre(v, iv);
      double ulo, uhi;
      if (!stadium_row(A, B, tool.radius, o[v], ulo, uhi)) continue;
      const int iu0 = std::max(first(u), int(std::ceil((ulo - lo_[u]) / cell_[u] - 0.5)));
      const int iu1 = std::min(last(u), int(std::floor((uhi - lo_[u]) / cell_[u] - 0.5)));
      const size_t tile_row = size_t(iv / tile) * size_t(g.tiles_u);
      for (int iu = iu0; iu <= iu1; ++iu) {
        if (iu == iu0 || iu % tile == 0) {  // a whole tile out of the tool's reach along the axis
          const size_t t = tile_row + size_t(iu / tile);
          if (g.tile_top[t] <= skip_top || g.tile_bottom[t] >= skip_bottom) {
            iu = (iu / tile + 1) * tile - 1;
            continue;
          }
        }
        const size_t idx = size_t(iu) + size_t(g.nu) * iv;
        if (g.top[idx] <= skip_top || g.bottom[idx] >= skip_bottom) continue;
        o[u] = centre(u, iu);
        double t0, t1;
        if (!line_interval(tool, pose, o, k, t0, t1)) continue;
        if (g.top[idx] <= t0 + tolerance_ || g.bottom[idx] >= t1 - tolerance_) continue;
        if (subtract_interval(g.line[idx], t0, t1, tolerance_)) {
          refresh_extent(g, idx);
          const size_t t = tile_row + size_t(iu / tile);
          if (!g.tile_dirty[t]) g.tile_dirty[t] = 1, dirty_.push_back(t);
        }
      }
    }
    for (size_t t : dirty_) refresh_tile(g, t);
    dirty_.clear();
  }
}

bool DexelStock::cut_line(int axis, int iu, int iv, double t0, double t1) {
  DexelGrid& g = grid_[axis];
  const size_t idx = size_t(iu) + size_t(g.nu) * iv;
  if (g.top[idx] <= t0 + tolerance_ || g.bottom[idx] >= t1 - tolerance_) return false;
  if (!subtract_interval(g.line[idx], t0, t1, tolerance_)) return false;
  refresh_extent(g, idx);
  const size_t t = size_t(iv / tile) * size_t(g.tiles_u) + size_t(iu / tile);
  if (!g.tile_dirty[t]) g.tile_dirty[t] = 1, stale_[axis].push_back(t);
  return true;
}

void DexelStock::refresh_tile(DexelGrid& g, size_t t) {
  g.tile_dirty[t] = 0;
  const int tu = int(t % size_t(g.tiles_u)), tv = int(t / size_t(g.tiles_u));
  double top = -std::numeric_limits<double>::infinity(), bottom = -top;
  for (int iv = tv * tile; iv < std::min(g.nv, (tv + 1) * tile); ++iv)
    for (int iu = tu * tile; iu < std::min(g.nu, (tu + 1) * tile); ++iu) {
      const size_t idx = size_t(iu) + size_t(g.nu) * iv;
      top = std::max(top, g.top[idx]), bottom = std::min(bottom, g.bottom[idx]);
    }
  g.tile_top[t] = top, g.tile_bottom[t] = bottom;
}

void DexelStock::remove_move(const EndMill& tool, const ToolPose& from, const ToolPose& to) {
  const double spacing = 0.25 * cell_.minCoeff();
  const double tip_move = (to.tip - from.tip).norm();
  const double top_move = (to.tip + tool.flute_length * to.axis - from.tip - tool.flute_length * from.axis).norm();
  const double n = std::ceil(std::max(tip_move, top_move) / spacing);
  if (!(n < 1e7)) throw UserError("a tool move of " + std::to_string(tip_move) + " m is too long for the stock");
  const int steps = std::max(1, int(n));
  for (int i = 1; i <= steps; ++i) {
    const double s = double(i) / steps;
    ToolPose p;
    p.tip = from.tip + s * (to.tip - from.tip);
    p.axis = (from.axis + s * (to.axis - from.axis)).normalized();
    remove(tool, p);
  }
}

}  // namespace robomill::stock
