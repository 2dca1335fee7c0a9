#pragma once
// A G-code toolpath (the RS-274/NGC subset CAM hands over for a 2.5-D cut; LinuxCNC's
// interpreter documentation is the reference for the words): G0 rapid and G1 feed lines, G2
// (clockwise seen from +z) and G3 arcs in the XY plane with I, J centre offsets or a radius R (R < 0:
// the arc longer than half a turn), helical when Z changes, F feed in mm/min, G17, G21, G90, S
// spindle speed (rpm), M3/M4/M5/M2/M30 (no motion), N line numbers, comments in ( ) or after ;.
// Coordinates are absolute millimetres in the program's frame; everything else (G20 inches, G91
// incremental, other planes, unknown words) is refused with FILE:LINE.
//
// Timing: the set point starts at `start` (the tool's position when the motion starts) and
// traverses every segment with a trapezoidal speed profile, from rest to the feed (G0: the rapid
// speed) and back to rest at the segment's end under the acceleration limit (exact stop at every
// corner, as G61); a segment too short to reach its speed peaks lower (a triangle).
#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

namespace robomill::control {

struct ToolpathLimits {
  double acceleration = 0.5;  // m/s^2, along the path at start and stop of every segment
  double rapid_speed = 0.05;  // m/s, G0
};

struct ToolpathSegment {
  Eigen::Vector3d from = Eigen::Vector3d::Zero(), to = Eigen::Vector3d::Zero();  // m
  bool arc = false;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // m, arcs
  double radius = 0, angle0 = 0, sweep = 0;          // m, rad (sweep > 0: counter-clockwise)
  double length = 0;       // m
  int motion = 1;          // G0, G1, G2 or G3
  double feed = 0;         // m/s programmed (G0: the rapid speed)
  double peak_speed = 0;   // m/s reached: the feed, or sqrt(a L) on a move too short for it
  double start_time = 0;   // s after the motion starts
  double duration = 0;     // s
  int line = 0;            // in the program
  Eigen::Vector3d point(double s) const;  // at arc length s from `from`
  // Distance from p (program frame, m) to the segment; `in_plane`: of their projections on XY.
  // Exact for lines and for arcs in a plane; on a helix, to the point at p's angle about the
  // centre (or the nearer end), which is the nearest one where the helix is flat against its radius.
  double distance(const Eigen::Vector3d& p, bool in_plane = false) const;
  bool reaches_feed() const { return peak_speed >= feed * (1 - 1e-12); }
};

class Toolpath {
 public:
  // Reads a program; `start` is where the tool is (program frame, m). Throws UserError FILE:LINE.
  static Toolpath read(const std::string& path, const Eigen::Vector3d& start, const ToolpathLimits& limits);
  // Set point `elapsed` seconds after the motion started (the end point after the last segment).
  Eigen::Vector3d position(double elapsed) const;
  double duration() const { return segments_.empty() ? 0 : segments_.back().start_time + segments_.back().duration; }
  const std::vector<ToolpathSegment>& segments() const { return segments_; }
  // Contour error: the distance from p (program frame, m) to the programmed path near the move the
  // set point is on `elapsed` s after the motion started (that move and the 8 before and after
  // it, rapids included: the path where the tool should be then, not a later pass that crosses
  // it); `in_plane`: on XY.
  double distance(const Eigen::Vector3d& p, double elapsed, bool in_plane = false) const;
  // The index of the move under way `elapsed` s after the motion started (0 before it, the last
  // after the end); -1 for a program without moves.
  long segment_index(double elapsed) const;
  // The arc length travelled along the move under way `elapsed` s after the motion started (m).
  double travelled(double elapsed) const;
  std::optional<double> spindle_speed_rpm;  // the program's S word, if any
  std::string file;

 private:
  std::vector<ToolpathSegment> segments_;
  Eigen::Vector3d start_ = Eigen::Vector3d::Zero();
  double acceleration_ = 0.5;
};

}  // namespace robomill::control
