#include "milling/surface.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "core/error.hpp"
#include "milling/forces.hpp"

namespace robomill::milling {
namespace {
using Eigen::Vector2d;

double cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

double signed_area(const std::vector<Vector2d>& poly) {
  double a = 0;
  for (size_t i = 0; i < poly.size(); ++i) a += cross(poly[i], poly[(i + 1) % poly.size()]);
  return 0.5 * a;
}
}  // namespace

std::vector<Vector2d> Surface::rectangle(double width, double height) {
  if (!(width > 0) || !(height > 0))
    throw UserError("workpiece rectangle needs a positive width and height");
  return {Vector2d(0, 0), Vector2d(0, -height), Vector2d(width, -height), Vector2d(width, 0)};
}

void Surface::check_grid(const std::vector<Vector2d>& polygon, int discs, double cell_size) {
  Vector2d lo = polygon[0], hi = polygon[0];
  for (const auto& p : polygon) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double nx = std::ceil((hi.x() - lo.x()) / cell_size) + 6, ny = std::ceil((hi.y() - lo.y()) / cell_size) + 6;
  if (!(nx * ny * discs <= 1e8)) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "the workpiece's surface grid would be %.3g x %.3g cells of %.3g m over %d discs, more than 1e8 "
                  "cells: a workpiece of %.3g x %.3g m is larger than this tool can mill",
                  nx, ny, cell_size, discs, hi.x() - lo.x(), hi.y() - lo.y());
    throw UserError(text);
  }
}

Surface::Surface(const std::vector<Vector2d>& polygon_in, int discs, double cell_size) {
  if (polygon_in.size() < 3) throw UserError("workpiece polygon needs at least 3 points");
  if (discs < 1) throw UserError("surface needs at least one disc");
  if (!(cell_size > 0)) throw UserError("surface grid cell size must be positive");
  std::vector<Vector2d> polygon = polygon_in;
  double a = signed_area(polygon);
  if (std::abs(a) <= 0) throw UserError("workpiece polygon has zero area");
  if (a < 0) std::reverse(polygon.begin(), polygon.end());  // material on the left
  check_grid(polygon, discs, cell_size);
  cell_ = cell_size;
  inverse_cell_ = 1 / cell_size;
  Vector2d lo = polygon[0], hi = polygon[0];
  for (const auto& p : polygon) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  origin_ = lo - Vector2d(2 * cell_, 2 * cell_);
  nx_ = static_cast<int>(std::ceil((hi.x() - origin_.x()) / cell_)) + 2;
  ny_ = static_cast<int>(std::ceil((hi.y() - origin_.y()) / cell_)) + 2;
  disc_.resize(discs);
  for (auto& d : disc_) {
    d.cell.resize(size_t(nx_) * ny_);
    d.known.assign(size_t(nx_) * ny_, -1);
    int first = -1, last = -1;
    for (size_t i = 0; i < polygon.size(); ++i) {
      const Vector2d& p0 = polygon[i];
      const Vector2d& p1 = polygon[(i + 1) % polygon.size()];
      int pieces = std::max(1, int(std::ceil((p1 - p0).norm() / cell_)));
      for (int k = 0; k < pieces; ++k) {
        int n = new_node(d, p0 + (p1 - p0) * (double(k) / pieces));
        if (last >= 0) d.next[last] = n;
        if (first < 0) first = n;
        last = n;
      }
    }
    d.next[last] = first;
    for (size_t n = 0; n < d.point.size(); ++n) index_edge(d, int(n));
  }
}

int Surface::new_node(Disc& d, const Vector2d& p) {
  if (!d.free_nodes.empty()) {
    int n = d.free_nodes.back();
    d.free_nodes.pop_back();
    d.point[n] = p;
    d.next[n] = -1;
    d.alive[n] = 1;
    return n;
  }
  d.point.push_back(p);
  d.next.push_back(-1);
  d.alive.push_back(1);
  return int(d.point.size()) - 1;
}

inline int Surface::cell_index(double v, int n) {
  // floor(v) clamped to [0, n - 1]; the comparisons first, so no huge or NaN value is converted
  if (!(v >= 1)) return 0;
  if (v >= n - 1) return n - 1;
  return int(v);
}

inline void Surface::cell_range(const Vector2d& lo, const Vector2d& hi, int& i0, int& i1, int& j0,
                         int& j1) const {
  i0 = cell_index((lo.x() - origin_.x()) * inverse_cell_, nx_);
  i1 = cell_index((hi.x() - origin_.x()) * inverse_cell_, nx_);
  j0 = cell_index((lo.y() - origin_.y()) * inverse_cell_, ny_);
  j1 = cell_index((hi.y() - origin_.y()) * inverse_cell_, ny_);
}

void Surface::index_edge(Disc& d, int a) {
  const Vector2d& pa = d.point[a];
  const Vector2d& pb = d.point[d.next[a]];
  int i0, i1, j0, j1;
  cell_range(pa.cwiseMin(pb), pa.cwiseMax(pb), i0, i1, j0, j1);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) d.cell[size_t(j) * nx_ + i].push_back(a);
}

void Surface::unindex_edge(Disc& d, int a) {
  const Vector2d& pa = d.point[a];
  const Vector2d& pb = d.point[d.next[a]];
  int i0, i1, j0, j1;
  cell_range(pa.cwiseMin(pb), pa.cwiseMax(pb), i0, i1, j0, j1);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      auto& c = d.cell[size_t(j) * nx_ + i];
      // from the back: the edges an erasure removes are mostly the recent ones (an edge is listed
      // once per cell, so the one found is the same from either end)
      auto it = std::find(c.rbegin(), c.rend(), a);
      if (it != c.rend()) {
        *it = c.back();
        c.pop_back();
      }
    }
}

void Surface::unindex_edges(Disc& d, EraseWorkspace& ws) {
  // An erasure takes out tens of short edges, mostly of the same few cells: one pass over each
  // cell's list (order kept) instead of a search per edge and cell.
  if (ws.unlisting.size() < d.point.size()) ws.unlisting.resize(d.point.size(), 0);
  ws.cells.clear();
  for (int a : ws.unlisted) {
    ws.unlisting[a] = 1;
    const Vector2d& pa = d.point[a];
    const Vector2d& pb = d.point[d.next[a]];
    int i0, i1, j0, j1;
    cell_range(pa.cwiseMin(pb), pa.cwiseMax(pb), i0, i1, j0, j1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const int c = j * nx_ + i;
        if (std::find(ws.cells.begin(), ws.cells.end(), c) == ws.cells.end()) ws.cells.push_back(c);
      }
  }
  for (int c : ws.cells) {
    auto& list = d.cell[size_t(c)];
    list.erase(std::remove_if(list.begin(), list.end(), [&](int a) { return ws.unlisting[a] != 0; }), list.end());
  }
  for (int a : ws.unlisted) ws.unlisting[a] = 0;
}

void Surface::delete_chain(Disc& d, int start) {
  int x = start;
  do {
    int n = d.next[x];
    unindex_edge(d, x);
    d.alive[x] = 0;
    d.free_nodes.push_back(x);
    x = n;
  } while (x != start && d.alive[x]);
}

void Surface::gather(int disc, const Vector2d& lo, const Vector2d& hi,
                     std::vector<int>& out) const {
  const Disc& d = disc_[disc];
  int i0, i1, j0, j1;
  cell_range(lo, hi, i0, i1, j0, j1);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const auto& c = d.cell[size_t(j) * nx_ + i];
      out.insert(out.end(), c.begin(), c.end());
    }
}

void Surface::gather_segment(int disc, const Vector2d& a, const Vector2d& b,
                             std::vector<int>& out) const {
  // Cell walk along the segment (Amanatides & Woo 1987).
  const Disc& d = disc_[disc];
  const double fx = (a.x() - origin_.x()) * inverse_cell_, fy = (a.y() - origin_.y()) * inverse_cell_;
  const double gx = (b.x() - origin_.x()) * inverse_cell_, gy = (b.y() - origin_.y()) * inverse_cell_;
  int i = int(std::floor(fx)), j = int(std::floor(fy));
  const int i_end = int(std::floor(gx)), j_end = int(std::floor(gy));
  const double dx = gx - fx, dy = gy - fy;
  const int si = dx > 0 ? 1 : -1, sj = dy > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  double tx = dx != 0 ? (si > 0 ? i + 1 - fx : fx - i) / std::abs(dx) : inf;
  double ty = dy != 0 ? (sj > 0 ? j + 1 - fy : fy - j) / std::abs(dy) : inf;
  const double step_x = dx != 0 ? 1 / std::abs(dx) : inf, step_y = dy != 0 ? 1 / std::abs(dy) : inf;
  const int guard = std::abs(i_end - i) + std::abs(j_end - j) + 2;
  for (int n = 0; n < guard; ++n) {
    if (i >= 0 && i < nx_ && j >= 0 && j < ny_) {
      const auto& c = d.cell[size_t(j) * nx_ + i];
      out.insert(out.end(), c.begin(), c.end());
    }
    if (i == i_end && j == j_end) break;
    if (tx < ty)
      tx += step_x, i += si;
    else
      ty += step_y, j += sj;
  }
}

ChipHit Surface::chip(int disc, const Vector2d& origin, const Vector2d& dir, double radius,
                      const std::vector<int>& candidates) const {
  const Disc& d = disc_[disc];
  // Crossings of the ray with the boundary: distance s along the ray, whether the ray enters the
  // material there, and d(s)/d(origin).
  auto nearest_below = [&](double limit, bool only_entering, double& s_best, bool& entering,
                           Vector2d& ds, int& edge) {
    s_best = -1;
    for (int a : candidates) {
      const Vector2d& pa = d.point[a];
      const Vector2d e = d.point[d.next[a]] - pa;
      double denom = cross(dir, e);
      if (denom == 0) continue;
      Vector2d w = pa - origin;
      double s = cross(w, e) / denom;
      if (s < 0 || s > limit || s <= s_best) continue;
      double t = cross(w, dir) / denom;
      if (t < 0 || t >= 1) continue;  // half-open: a ray through a vertex meets one edge
      bool in = cross(e, dir) > 0;    // material is on the left of every edge
      if (only_entering && !in) continue;
      if (s >= limit && only_entering) continue;
      s_best = s;
      entering = in;
      edge = a;
      Vector2d n(-e.y(), e.x());
      ds = -n / n.dot(dir);
    }
  };
  ChipHit hit;
  double s_last;
  bool entering = false;
  Vector2d ds_last;
  int edge_last = -1, edge_in = -1;
  nearest_below(radius, false, s_last, entering, ds_last, edge_last);
  if (s_last < 0) return hit;
  if (entering) {  // the tooth tip is in the material
    hit.thickness = radius - s_last;
    hit.dthickness_dcentre = -ds_last;
    hit.mode = 1, hit.edge = edge_last;
    return hit;
  }
  // The tip has just left the material through a surface at s_last < R: the chip fades out over
  // a band of exit_band, so that the force is continuous in the tool position (Newton needs it).
  const double gap = radius - s_last;
  if (gap >= exit_band) return hit;
  double s_in;
  bool unused;
  Vector2d ds_in;
  nearest_below(s_last, true, s_in, unused, ds_in, edge_in);
  if (s_in < 0) return hit;
  const double weight = 1 - gap / exit_band, raw = s_last - s_in;
  hit.thickness = weight * raw;
  hit.dthickness_dcentre = weight * (ds_last - ds_in) + raw * ds_last / exit_band;
  hit.fade = weight, hit.dfade_dcentre = ds_last / exit_band;
  hit.mode = 2, hit.edge = edge_last, hit.edge_in = edge_in;
  return hit;
}

ChipHit Surface::chip_again(int disc, const Vector2d& origin, const Vector2d& dir, double radius,
                            const ChipHit& prev) const {
  const Disc& d = disc_[disc];
  ChipHit hit = prev;
  hit.thickness = 0;
  hit.dthickness_dcentre.setZero();
  hit.fade = 1, hit.dfade_dcentre.setZero();
  auto along = [&](int a, double& s, Vector2d& ds) {  // ray against the line of edge a
    const Vector2d& pa = d.point[a];
    const Vector2d e = d.point[d.next[a]] - pa;
    const Vector2d n(-e.y(), e.x());
    const double nd = n.dot(dir);
    if (nd == 0) return false;
    s = n.dot(pa - origin) / nd;
    ds = -n / nd;
    return true;
  };
  double s, s_in;
  Vector2d ds, ds_in;
  if (prev.mode == 1 && along(prev.edge, s, ds)) {
    if (s < radius) hit.thickness = radius - s, hit.dthickness_dcentre = -ds;
  } else if (prev.mode == 2 && along(prev.edge, s, ds) && along(prev.edge_in, s_in, ds_in)) {
    const double gap = radius - s, raw = s - s_in;
    if (gap <= 0) {
      hit.thickness = std::max(0.0, radius - s_in);
      if (hit.thickness > 0) hit.dthickness_dcentre = -ds_in;
    } else if (gap < exit_band && raw > 0) {
      const double weight = 1 - gap / exit_band;
      hit.thickness = weight * raw;
      hit.dthickness_dcentre = weight * (ds - ds_in) + raw * ds / exit_band;
      hit.fade = weight, hit.dfade_dcentre = ds / exit_band;
    }
  }
  return hit;
}

bool Surface::contains(int disc, const Vector2d& p) const {
  const Disc& d = disc_[disc];
  int i0, i1, j0, j1;
  cell_range(p, p, i0, i1, j0, j1);
  if (p.x() < origin_.x() || p.y() < origin_.y() || p.x() > origin_.x() + nx_ * cell_ ||
      p.y() > origin_.y() + ny_ * cell_)
    return false;
  // A cell no edge meets is wholly in or out of the material: its answer is kept.
  const size_t row = size_t(j0) * nx_, cell = row + i0;
  const bool empty = d.cell[cell].empty();
  if (empty && d.known[cell] >= 0) return d.known[cell] == 1;
  // Crossings of the ray to +x. An edge is listed in every cell of its box, so each crossing is
  // counted in the one cell of the row that holds its x (as index_edge computes cells; x kept
  // within the edge's box against round-off): no list of the edges seen, no sort. The ray stops
  // at the first cell without edges whose answer is known (no crossing can be counted in it):
  // the point is in the material if that cell is and the crossings up to it are even.
  int count = 0;
  for (int i = i0; i < nx_; ++i) {
    const auto& c = d.cell[row + i];
    if (i > i0 && c.empty() && d.known[row + i] >= 0) {
      count += d.known[row + i];
      break;
    }
    for (int a : c) {
      const Vector2d& pa = d.point[a];
      const Vector2d& pb = d.point[d.next[a]];
      if ((pa.y() > p.y()) == (pb.y() > p.y())) continue;
      const double x = std::clamp(pa.x() + (p.y() - pa.y()) * (pb.x() - pa.x()) / (pb.y() - pa.y()),
                                  std::min(pa.x(), pb.x()), std::max(pa.x(), pb.x()));
      if (cell_index((x - origin_.x()) * inverse_cell_, nx_) == i && x > p.x()) ++count;
    }
  }
  if (empty) d.known[cell] = static_cast<signed char>(count % 2);
  return count % 2 == 1;
}

bool Surface::erase(int disc, const std::vector<Vector2d>& E, EraseWorkspace& ws) {
  Disc& d = disc_[disc];
  const int n = int(E.size());
  if (n < 3) return true;
  Vector2d lo = E[0], hi = E[0];
  for (const auto& p : E) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  struct ForgetCells {  // on every return path: the material may have changed in the box
    const Surface& s;
    Disc& d;
    const Vector2d &lo, &hi;
    ~ForgetCells() {
      int i0, i1, j0, j1;
      s.cell_range(lo, hi, i0, i1, j0, j1);
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
          signed char& known = d.known[size_t(j) * s.nx_ + i];
          if (known == 1) known = -1;  // (free stays free: material is only removed)
        }
    }
  } forget_cells{*this, d, lo, hi};
  ws.candidates.clear();
  gather(disc, lo, hi, ws.candidates);
  // Unique edges meeting the eraser's box, in linear time: a slot per node instead of a sort.
  if (ws.slot.size() < d.point.size()) ws.slot.resize(d.point.size(), -1);
  {
    size_t kept = 0;
    for (int a : ws.candidates) {
      if (ws.slot[a] >= 0) continue;
      const Vector2d& pa = d.point[a];
      const Vector2d& pb = d.point[d.next[a]];
      if (std::max(pa.x(), pb.x()) < lo.x() || std::min(pa.x(), pb.x()) > hi.x() ||
          std::max(pa.y(), pb.y()) < lo.y() || std::min(pa.y(), pb.y()) > hi.y())
        continue;  // its cell meets the box, the edge does not
      ws.slot[a] = int(kept);
      ws.candidates[kept++] = a;
    }
    ws.candidates.resize(kept);
  }
  struct ClearSlots {  // every return path leaves the slots at -1
    EraseWorkspace& ws;
    ~ClearSlots() {
      for (int a : ws.candidates) ws.slot[a] = -1;
    }
  } clear_slots{ws};
  ws.candidate_inside.assign(ws.candidates.size(), 0);
  ws.crossings.clear();
  auto boundary_position = [&](int k, const Vector2d& p) {
    const Vector2d ex = E[(k + 1) % n] - E[k];
    double u = std::clamp((p - E[k]).dot(ex) / ex.squaredNorm(), 0.0, 1.0);
    double s = k + u;
    return s >= n ? s - n : s;
  };
  // Cyrus-Beck clipping of every nearby edge; a point on the eraser boundary counts as outside,
  // the same test for both edges of a vertex, so entries and exits alternate along each chain.
  // Cutting through material, most candidates lie wholly inside the eraser (the nodes it
  // removes): each start node is first tested alone (one product per side instead of two, and
  // the first side it is outside of ends the test), and an edge between two inside nodes needs no
  // clipping. Each test tries first the side that last separated (the results do not depend on
  // the order of the sides). The other edges are clipped whole.
  ws.sides.resize(size_t(n));
  for (int k = 0; k < n; ++k) ws.sides[size_t(k)] = E[(k + 1) % n] - E[k];
  auto is_inside_candidate = [&](int node) {
    return size_t(node) < ws.slot.size() && ws.slot[node] >= 0 &&
           ws.candidate_inside[ws.slot[node]];
  };
  int first_side = 0;
  for (size_t ci = 0; ci < ws.candidates.size(); ++ci) {
    const Vector2d& pa = d.point[ws.candidates[ci]];
    bool inside = true;
    for (int i = 0, k = first_side; inside && i < n; ++i, k = k + 1 == n ? 0 : k + 1)
      if (cross(ws.sides[size_t(k)], pa - E[k]) <= 0) inside = false, first_side = k;
    ws.candidate_inside[ci] = inside;
  }
  for (size_t ci = 0; ci < ws.candidates.size(); ++ci) {
    int a = ws.candidates[ci], b = d.next[a];
    if (ws.candidate_inside[ci] && is_inside_candidate(b)) continue;  // wholly inside
    const Vector2d& pa = d.point[a];
    const Vector2d& pb = d.point[b];
    double t0 = 0, t1 = 1;
    int k0 = -1, k1 = -1;
    bool empty = false;
    for (int i = 0, k = first_side; i < n; ++i, k = k + 1 == n ? 0 : k + 1) {
      const Vector2d& ex = ws.sides[size_t(k)];
      double oa = cross(ex, pa - E[k]), ob = cross(ex, pb - E[k]);
      if (oa <= 0 && ob <= 0) {  // wholly outside this side
        empty = true;
        first_side = k;
        break;
      }
      if (oa > 0 && ob > 0) continue;
      double t = oa / (oa - ob);
      if (oa <= 0) {
        if (k0 < 0 || t > t0) t0 = t, k0 = k;
      } else {
        if (k1 < 0 || t < t1) t1 = t, k1 = k;
      }
    }
    if (empty || t0 >= t1) continue;
    if (k0 >= 0) {
      Vector2d p = pa + t0 * (pb - pa);
      ws.crossings.push_back({a, b, t0, boundary_position(k0, p), true, p, -1});
    }
    if (k1 >= 0) {
      Vector2d p = pa + t1 * (pb - pa);
      ws.crossings.push_back({a, b, t1, boundary_position(k1, p), false, p, -1});
    }
  }
  auto exit_on_edge = [&](int a) {
    for (const auto& c : ws.crossings)
      if (!c.entry && c.a == a) return &c;
    return static_cast<const EraseWorkspace::Crossing*>(nullptr);
  };

  // Check everything before changing anything.
  const int nc = int(ws.crossings.size());
  std::sort(ws.crossings.begin(), ws.crossings.end(),
            [](const auto& x, const auto& y) { return x.s < y.s; });
  if (nc % 2) return ++failed_, false;
  for (int i = 0; i < nc; ++i)
    if (ws.crossings[i].entry == ws.crossings[(i + 1) % nc].entry) return ++failed_, false;
  ws.removed.clear();
  for (const auto& c : ws.crossings) {
    if (!c.entry) continue;
    const auto* x = exit_on_edge(c.a);
    if (x && x->t > c.t) continue;  // the edge passes through the eraser
    int node = c.b;
    for (size_t guard = 0;; ++guard) {
      if (guard > ws.candidates.size() || !is_inside_candidate(node)) return ++failed_, false;
      ws.removed.push_back(node);
      if (exit_on_edge(node)) break;
      node = d.next[node];
    }
  }
  std::sort(ws.removed.begin(), ws.removed.end());
  if (std::adjacent_find(ws.removed.begin(), ws.removed.end()) != ws.removed.end())
    return ++failed_, false;

  // Chains lying wholly inside the eraser (no crossing on them) disappear.
  for (size_t ci = 0; ci < ws.candidates.size(); ++ci) {
    int a = ws.candidates[ci];
    if (!ws.candidate_inside[ci] || !d.alive[a]) continue;
    if (std::binary_search(ws.removed.begin(), ws.removed.end(), a)) continue;
    delete_chain(d, a);
    // Until the eraser is put back as a hole, the region of a deleted hole reads as material:
    // the cells of the box may not stay known free.
    int i0, i1, j0, j1;
    cell_range(lo, hi, i0, i1, j0, j1);
    for (int j = j0; j <= j1; ++j) std::fill_n(d.known.begin() + size_t(j) * nx_ + i0, i1 - i0 + 1, -1);
  }
  auto link_to = [&](int from, const Vector2d& to) {  // new nodes from `from` towards `to`
    const Vector2d p0 = d.point[from];
    int pieces = std::max(1, int(std::ceil((to - p0).norm() / cell_)));
    for (int k = 1; k < pieces; ++k) {
      int m = new_node(d, p0 + (to - p0) * (double(k) / pieces));
      d.next[from] = m;
      from = m;
    }
    return from;
  };
  if (nc == 0) {
    // Either the eraser is in free space, or wholly inside the material: a new hole.
    Vector2d centroid = Vector2d::Zero();
    for (const auto& p : E) centroid += p / n;
    if (!contains(disc, centroid)) return true;
    int first = new_node(d, E[n - 1]);
    int last = first;
    for (int k = n - 2; k >= 0; --k) {  // clockwise: material stays on the left
      last = link_to(last, E[k]);
      int m = new_node(d, E[k]);
      d.next[last] = m;
      last = m;
    }
    last = link_to(last, E[n - 1]);
    d.next[last] = first;
    int x = first;
    do {
      index_edge(d, x);
      x = d.next[x];
    } while (x != first);
    return true;
  }

  ws.unlisted.clear();
  for (const auto& c : ws.crossings)
    if (c.entry) ws.unlisted.push_back(c.a);
  ws.unlisted.insert(ws.unlisted.end(), ws.removed.begin(), ws.removed.end());
  unindex_edges(d, ws);
  for (int x : ws.removed) d.alive[x] = 0, d.free_nodes.push_back(x);
  for (auto& c : ws.crossings) c.node = new_node(d, c.p);
  for (int i = 0; i < nc; ++i) {
    const auto& in = ws.crossings[i];
    if (!in.entry) continue;
    const auto& out = ws.crossings[(i - 1 + nc) % nc];  // next crossing clockwise on the eraser
    d.next[in.a] = in.node;
    int last = in.node;
    double s_in = in.s, s_out = out.s;
    if (s_out >= s_in) s_out -= n;
    for (int k = int(std::ceil(s_in)) - 1; k > s_out; --k) {
      const Vector2d& p = E[((k % n) + n) % n];
      last = link_to(last, p);
      int m = new_node(d, p);
      d.next[last] = m;
      last = m;
    }
    last = link_to(last, out.p);
    d.next[last] = out.node;
    d.next[out.node] = out.b;
    index_edge(d, in.a);
    for (int x = in.node;; x = d.next[x]) {
      index_edge(d, x);
      if (x == out.node) break;
    }
  }
  return true;
}

std::vector<std::vector<Vector2d>> Surface::chains(int disc) const {
  const Disc& d = disc_[disc];
  std::vector<char> seen(d.point.size(), 0);
  std::vector<std::vector<Vector2d>> out;
  for (size_t s = 0; s < d.point.size(); ++s) {
    if (!d.alive[s] || seen[s]) continue;
    out.emplace_back();
    for (int x = int(s); !seen[x]; x = d.next[x]) {
      seen[x] = 1;
      out.back().push_back(d.point[x]);
    }
  }
  return out;
}

double Surface::area(int disc) const {
  const Disc& d = disc_[disc];
  double a = 0;
  for (size_t s = 0; s < d.point.size(); ++s)
    if (d.alive[s]) a += cross(d.point[s], d.point[d.next[s]]);
  return 0.5 * a;
}

int Surface::edge_count(int disc) const {
  const Disc& d = disc_[disc];
  return int(std::count(d.alive.begin(), d.alive.end(), char(1)));
}

void convex_hull(std::vector<Vector2d>& pts, std::vector<Vector2d>& hull) {
  std::sort(pts.begin(), pts.end(), [](const Vector2d& a, const Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  hull.clear();
  if (pts.size() < 3) {
    hull = pts;
    return;
  }
  auto turn = [](const Vector2d& o, const Vector2d& a, const Vector2d& b) {
    return cross(a - o, b - o);
  };
  for (const auto& p : pts) {  // lower hull
    while (hull.size() >= 2 && turn(hull[hull.size() - 2], hull.back(), p) <= 0) hull.pop_back();
    hull.push_back(p);
  }
  size_t lower = hull.size() + 1;
  for (int i = int(pts.size()) - 2; i >= 0; --i) {  // upper hull
    while (hull.size() >= lower && turn(hull[hull.size() - 2], hull.back(), pts[i]) <= 0)
      hull.pop_back();
    hull.push_back(pts[i]);
  }
  hull.pop_back();
}

void erase_swept(const Tool& tool, Surface& surface, double theta0, const Vector2d& centre0,
                 double theta1, const Vector2d& centre1, double max_angle_step, double overlap,
                 EraseWorkspace& ws, const std::vector<double>* engagement) {
  const double sweep = theta1 - theta0;
  if (!(sweep > 0)) return;
  const int pieces = int(std::ceil(sweep / (0.5 * M_PI)));  // keep each eraser well below pi
  auto centre_at = [&](double th) {
    return runout_centre(tool, th, centre0 + (centre1 - centre0) * ((th - theta0) / sweep));
  };
  for (int piece = 0; piece < pieces; ++piece) {
    const double a1 = theta0 + sweep * (piece + 1) / pieces;
    const double a0 = theta0 + sweep * piece / pieces - overlap;
    const int steps = std::max(1, int(std::ceil((a1 - a0) / max_angle_step)));
    // The tool centre along the arc is the same for every tooth and disc.
    ws.centres.resize(size_t(steps) + 1);
    for (int i = 0; i <= steps; ++i) ws.centres[size_t(i)] = centre_at(a0 + (a1 - a0) * i / steps);
    const Vector2d middle = 0.5 * (centre_at(a0) + centre_at(a1));
    // Every tip's direction turns by the same angle every chord: a rotation instead of a sine and
    // cosine per point (the error grows by an ulp a chord, 1e-17 m over a step's arc), and the
    // teeth's directions at a0 are their offsets turned by the spindle angle (tooth_radial).
    // (as a matrix: Eigen's Rotation2D keeps the angle and takes its sine and cosine at every product)
    const Eigen::Matrix2d chord = Eigen::Rotation2Dd(tool.direction * (a1 - a0) / steps).toRotationMatrix();
    const Vector2d turn0(std::cos(tool.direction * a0), std::sin(tool.direction * a0));
    for (int k = 0; k < tool.discs; ++k)
      for (int j = 0; j < tool.teeth; ++j) {
        if (engagement && !((*engagement)[k] > 0)) continue;
        ws.points.clear();
        ws.points.push_back(middle);
        Vector2d tip = tooth_radial(tool, j, k, turn0);
        for (int i = 0; i <= steps; ++i) {
          ws.points.push_back(ws.centres[size_t(i)] + tool.radius * tip);
          tip = chord * tip;
        }
        convex_hull(ws.points, ws.hull);
        surface.erase(k, ws.hull, ws);
      }
  }
}

void write_surface_csv(const Surface& surface, const std::string& path) {
  std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw UserError(path + ": cannot write");
    out << "disc,chain,x_m,y_m\n";
    out.precision(10);
    for (int k = 0; k < surface.discs(); ++k) {
      auto chains = surface.chains(k);
      for (size_t c = 0; c < chains.size(); ++c)
        for (const auto& p : chains[c]) out << k << ',' << c << ',' << p.x() << ',' << p.y() << '\n';
    }
    if (!out) throw UserError(path + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw UserError(path + ": cannot rename");
}

}  // namespace robomill::milling
