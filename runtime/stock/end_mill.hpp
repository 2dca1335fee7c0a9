#pragma once
// The solid an end mill sweeps while it spins (a solid of revolution about its axis), in any
// orientation, and where a line along a coordinate axis crosses it: what the dexel stock
// (stock/dexel.hpp) removes. Flat: a cylinder with its end face; ball: a capsule end (a
// hemisphere of the tool radius); bull nose: a cylinder rounded by a torus of the corner radius.
// All three are convex, so a line crosses each in one interval.
#include <Eigen/Dense>

namespace robomill::stock {

enum class EndShape { flat, ball, bull };

struct EndMill {
  EndShape shape = EndShape::flat;
  double radius = 0;         // m
  double corner_radius = 0;  // m: 0 flat, the radius for a ball, between for a bull nose
  double flute_length = 0;   // m, the cutting part's length from the tip up the axis
};

// Checks the dimensions (UserError naming the bad one) and sets corner_radius for flat and ball.
EndMill make_end_mill(EndShape shape, double radius, double corner_radius, double flute_length);

// Where the tool is: its tip (the lowest point on the axis) and its axis, unit, from the tip
// towards the spindle.
struct ToolPose {
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
};

// Radius of the tool's profile at height h above the tip (0 <= h <= flute_length).
double profile_radius(const EndMill& tool, double h);

// The interval [t0, t1] of the line origin + t * e_k (k the coordinate axis 0, 1, 2) inside the
// tool; false when the line misses it. Closed form for flat and ball; for the bull nose's torus a
// bracketed search on the (convex) distance to the corner's core disc, to 1e-11 m.
bool line_interval(const EndMill& tool, const ToolPose& pose, const Eigen::Vector3d& origin, int k,
                   double& t0, double& t1);

// The axis-aligned box around the tool (the cylinder of its radius over the flute length).
void bounding_box(const EndMill& tool, const ToolPose& pose, Eigen::Vector3d& lo, Eigen::Vector3d& hi);

}  // namespace robomill::stock
