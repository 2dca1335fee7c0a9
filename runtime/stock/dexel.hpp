#pragma once
// A tri-dexel workpiece (Van Hook 1986; Müller, Surmann & Weinert 2003): three orthogonal grids
// of lines, along x, y and z, each line holding the sorted segments where it runs through
// material. The tool removes from every line it crosses the interval inside its solid
// (stock/end_mill.hpp), so the stock is 3-D (any tool orientation, ramps, helices) with the exact
// material boundary along each line; between lines the resolution is one cell. Coordinates are
// the workpiece frame's (top face z = 0 for the cases, material below), m.
#include <Eigen/Dense>
#include <algorithm>
#include <vector>

#include "stock/end_mill.hpp"

namespace robomill::stock {

struct Segment {
  double lo, hi;  // m along the line's axis, lo < hi
};

struct DexelGrid {
  int axis = 2;    // the lines run along this axis
  int u = 0, v = 1;  // the two other axes, (axis + 1) % 3 and (axis + 2) % 3
  int nu = 0, nv = 0;
  std::vector<std::vector<Segment>> line;  // line iu + nu * iv, sorted, disjoint
  // Extent of each line's material (bottom > top when empty): the cheap test that skips a line.
  std::vector<double> bottom, top;
  // The same over tiles of tile x tile lines, so that a step skips the machined floor a tile at a
  // time (kept conservative: refreshed after each removal that changed a line in it).
  int tiles_u = 0, tiles_v = 0;
  std::vector<double> tile_bottom, tile_top;
  std::vector<char> tile_dirty;
};

class DexelStock {
 public:
  // The prism of a simple polygon (x, y; either orientation) between z_bottom and z_top, in cells
  // of at most `resolution` (m) along each axis (the box is a whole number of cells). Throws
  // UserError for a bad polygon, size or resolution, or more than max_lines lines.
  DexelStock(const std::vector<Eigen::Vector2d>& polygon, double z_bottom, double z_top, double resolution);
  // The same with a resolution per axis (x, y, z), e.g. z cells that end where a tool tip cuts.
  DexelStock(const std::vector<Eigen::Vector2d>& polygon, double z_bottom, double z_top, const Eigen::Vector3d& resolution);
  static constexpr double max_lines = 5e7;  // about 3 GB of segments
  // Throws UserError when the stock would need more than max_lines lines (before any allocation).
  static void check_size(const Eigen::Vector3d& size, double resolution);

  const DexelGrid& grid(int axis) const { return grid_[axis]; }
  const Eigen::Vector3d& lower() const { return lo_; }
  const Eigen::Vector3d& upper() const { return hi_; }
  const Eigen::Vector3d& cell() const { return cell_; }
  int cells(int axis) const { return n_[axis]; }
  double centre(int axis, int i) const { return lo_[axis] + (i + 0.5) * cell_[axis]; }

  // Material volume (m^3) from the lines along `axis` (each segment times its cell's area); the
  // three agree to the resolution, the z lines' are the stock's volume (its STL's).
  double volume(int axis = 2) const;
  double initial_volume() const { return initial_volume_; }
  double removed_volume() const { return initial_volume_ - volume(2); }
  // Top of the material on the z line of cell (ix, iy); NaN when the line has none.
  double height(int ix, int iy) const;

  // Removes the tool's solid at one pose.
  void remove(const EndMill& tool, const ToolPose& pose);
  // Removes what the tool sweeps moving from `from` (already removed) to `to`: the union of its
  // solids at poses no point of the tool moves more than a quarter of the smallest cell between
  // (tip and axis interpolated linearly); the envelope between two of them is within
  // spacing^2 / (8 R) of the exact sweep (16 nm at 0.1 mm cells and a 5 mm radius).
  void remove_move(const EndMill& tool, const ToolPose& from, const ToolPose& to);

  // Removes [t0, t1] from line (iu, iv) of the grid along `axis`, keeping its extent (for the
  // tooth sweeps of stock/dexel_cut.hpp). Whether it changed.
  bool cut_line(int axis, int iu, int iv, double t0, double t1);

  // Material thinner than this along a line is left until the tool goes deeper (m): skipping the
  // lines a tool only grazes keeps a step cheap (1e-4 of a cell: 10 nm at 0.1 mm).
  double tolerance() const { return tolerance_; }

 private:
  Eigen::Vector3d lo_, hi_, cell_;
  int n_[3] = {0, 0, 0};
  DexelGrid grid_[3];
  double initial_volume_ = 0, tolerance_ = 0;
  static constexpr int tile = 8;
  std::vector<size_t> dirty_;
  std::vector<size_t> stale_[3];  // tiles cut_line changed, refreshed by the next remove()
  static void refresh_tile(DexelGrid& g, size_t t);
};

// Removes [t0, t1] from the sorted segments of one line, leaving no piece shorter than tol and
// ignoring overlaps shorter than tol. Returns whether the line changed.
bool subtract_interval(std::vector<Segment>& segments, double t0, double t1, double tol);

// Whether subtract_interval(segments, t0, t1, tol) would leave the segments as they are (no
// segment overlaps [t0, t1] by tol or more): then so would any part of [t0, t1].
inline bool leaves_unchanged(const std::vector<Segment>& segments, double t0, double t1, double tol) {
  for (const Segment& g : segments) {
    if (g.hi <= t0 + tol) continue;
    if (g.lo >= t1 - tol) return true;
    if (!(std::min(g.hi, t1) - std::max(g.lo, t0) < tol)) return false;
  }
  return true;
}

// The intervals of the line {coordinate `along`^1 = value} (along = 0: a line y = value, its x
// intervals; along = 1: x = value, its y intervals) inside the polygon, sorted.
std::vector<Segment> polygon_intervals(const std::vector<Eigen::Vector2d>& polygon, int along, double value);

}  // namespace robomill::stock
