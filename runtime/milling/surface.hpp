#pragma once
// 2.5D workpiece surface (Peigné, Paris & Brissaud 2003, "eraser of matter"): per axial disc the
// material boundary is a set of closed chains of linked segments, material on the left of each
// segment (outer boundaries counter-clockwise, holes clockwise). Material is only ever removed,
// by convex erasers (the area a tooth swept during one accepted step). A uniform grid indexes the
// segments so that a step costs the same whatever length has been machined.
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace robomill::milling {

struct Tool;

struct ChipHit {
  double thickness = 0;                                      // m
  Eigen::Vector2d dthickness_dcentre = Eigen::Vector2d::Zero();  // d(thickness)/d(ray origin)
  // What was hit, to re-evaluate the same configuration at nearby trial states: 0 nothing, 1 the
  // tip is in the material (edge: the entry crossing), 2 fading out (edge: exit, edge_in: entry).
  int mode = 0, edge = -1, edge_in = -1;
  // Exit fade factor (1 - gap / exit_band in mode 2, else 1) and its gradient: the edge force
  // fades out with it, as the chip does.
  double fade = 1;
  Eigen::Vector2d dfade_dcentre = Eigen::Vector2d::Zero();
};

struct EraseWorkspace {
  struct Crossing {
    int a, b;           // edge a -> b of the surface
    double t;           // position on the edge
    double s;           // position on the eraser boundary (edge index + fraction)
    bool entry;         // the surface chain enters the eraser here
    Eigen::Vector2d p;
    int node;
  };
  std::vector<int> candidates;
  std::vector<char> candidate_inside;
  std::vector<int> slot;  // per surface node: its place in `candidates`, -1 if none
  std::vector<Crossing> crossings;
  std::vector<int> removed;
  std::vector<Eigen::Vector2d> points, hull;
  std::vector<Eigen::Vector2d> centres;  // erase_swept: the tool centre at each chord's end
  std::vector<Eigen::Vector2d> sides;  // eraser edge vectors
  std::vector<int> unlisted, cells;  // erase: the edges it takes out of the grid, their cells
  std::vector<char> unlisting;       // per surface node: 1 while its edge is being taken out
};

class Surface {
 public:
  // `polygon`: a simple polygon (either orientation), copied to every disc. `cell_size`: grid cell
  // (m), a fraction of the tool radius is right. `max_edge`: initial edges are split to this length.
  Surface(const std::vector<Eigen::Vector2d>& polygon, int discs, double cell_size);

  // Throws UserError when the grid of `polygon` at `cell_size` over `discs` discs would be more
  // than 1e8 cells (over a gigabyte), checked in floating point before anything is allocated (a
  // workpiece of 1e300 m would overflow the cell counts).
  static void check_grid(const std::vector<Eigen::Vector2d>& polygon, int discs, double cell_size);

  // The paper's workpiece: upper-left corner at (0, 0), so [0, width] x [-height, 0].
  static std::vector<Eigen::Vector2d> rectangle(double width, double height);

  int discs() const { return static_cast<int>(disc_.size()); }
  double cell_size() const { return cell_; }

  // Appends the start nodes of the edges whose grid cells meet the box [lo, hi] (may repeat).
  void gather(int disc, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
              std::vector<int>& out) const;

  // Appends the start nodes of the edges whose cells the segment a-b passes through (may repeat).
  void gather_segment(int disc, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                      std::vector<int>& out) const;

  // Material thickness ending at the point origin + radius*direction along the ray from origin
  // (unit direction), among the candidate edges; 0 when that point is not in the material (except
  // within exit_band of the surface it just left, where the chip fades out linearly).
  ChipHit chip(int disc, const Eigen::Vector2d& origin, const Eigen::Vector2d& direction,
               double radius, const std::vector<int>& candidates) const;

  // The same chip thickness as `hit` found, with its edges' lines (not segments) for the ray: smooth
  // in the ray origin, for the trial states of one integrator step.
  ChipHit chip_again(int disc, const Eigen::Vector2d& origin, const Eigen::Vector2d& direction,
                     double radius, const ChipHit& hit) const;

  // Removes the material inside a convex polygon (counter-clockwise). Returns false (and leaves
  // the disc unchanged) in the rare case the intersections are numerically inconsistent.
  bool erase(int disc, const std::vector<Eigen::Vector2d>& convex, EraseWorkspace& ws);

  // Whether a point is inside the material of a disc (cost: one row of grid cells, or none in a
  // cell without edges whose answer is known). It fills a cache: not for threads sharing a Surface.
  bool contains(int disc, const Eigen::Vector2d& p) const;

  // Closed chains of a disc (each listed once, without repeating the first point).
  std::vector<std::vector<Eigen::Vector2d>> chains(int disc) const;
  double area(int disc) const;  // material area, m^2
  int edge_count(int disc) const;
  long failed_erasures() const { return failed_; }
  double exit_band = 1e-6;  // m

 private:
  struct Disc {
    std::vector<Eigen::Vector2d> point;
    std::vector<int> next;
    std::vector<char> alive;
    std::vector<int> free_nodes;
    std::vector<std::vector<int>> cell;  // start nodes of the edges meeting each cell
    // Per cell listing no edge (wholly in or out of the material): 1 material, 0 free, -1 not
    // known yet. An erasure forgets the cells of its box, the only ones whose material changes.
    mutable std::vector<signed char> known;
  };
  int new_node(Disc& d, const Eigen::Vector2d& p);
  // Every grid lookup goes through these two, so that an edge is found in the cells it was listed in.
  static int cell_index(double v, int n);  // v in cells from the origin
  void cell_range(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, int& i0, int& i1, int& j0,
                  int& j1) const;
  void index_edge(Disc& d, int a);
  void unindex_edge(Disc& d, int a);
  // The edges of ws.unlisted out of their cells, each cell's list walked once.
  void unindex_edges(Disc& d, EraseWorkspace& ws);
  void delete_chain(Disc& d, int start);

  std::vector<Disc> disc_;
  Eigen::Vector2d origin_;
  double cell_ = 0, inverse_cell_ = 0;
  int nx_ = 0, ny_ = 0;
  long failed_ = 0;
};

// Convex hull (counter-clockwise, no collinear points) of `points` into `hull`.
void convex_hull(std::vector<Eigen::Vector2d>& points, std::vector<Eigen::Vector2d>& hull);

// Material removed by every tooth on every disc while the spindle turned from angle theta0 (spindle
// axis at centre0) to theta1 (centre1): the area swept by each tooth's radial line, its tip path
// split into arcs of at most max_angle_step, starting `overlap` (rad) early so that consecutive
// erasers overlap instead of sharing an edge. With `engagement` (one factor per disc, the fraction
// of its thickness the tool reaches into), only the discs the tool reaches into are cut (a layer
// the tip grazes loses its material where the tool passed: the layered surface has no finer depth).
void erase_swept(const Tool& tool, Surface& surface, double theta0, const Eigen::Vector2d& centre0,
                 double theta1, const Eigen::Vector2d& centre1, double max_angle_step,
                 double overlap, EraseWorkspace& ws, const std::vector<double>* engagement = nullptr);

// Writes the chains of every disc as CSV (disc,chain,x,y), atomically.
void write_surface_csv(const Surface& surface, const std::string& path);

}  // namespace robomill::milling
