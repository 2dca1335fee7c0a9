#pragma once
// The cutting force a controller can know before it is sensed (`[controller]
// deflection_compensation = { force = "predicted" }`): the mean over a spindle revolution of the
// cutting law (milling/forces.hpp, Eq. 4: tangential, radial and axial shear and edge terms, the
// edge force's ramp over the first edge_ramp of chip included) for the programmed engagement at
// time t:
//   - the tool centre on the nominal path (the trajectory's set point, not the deflected tool), its
//     feed direction and feed per tooth c = |v| / (N n) from the nominal path's speed |v| in the
//     workpiece's top-face plane (n the spindle's revolutions per second);
//   - the depth: the nominal tip's height below the box's top face (z = 0 in the workpiece frame);
//   - the immersion: the tooth tips of the tool's front half (the feed side) that lie in the
//     initial stock (the box's top face) and outside what the nominal path has swept before t (a
//     disc of the tool's radius along every earlier move below the top face, and the current move
//     up to the tool): a first pass over the box, a pocket's re-entry into its own cut at a corner
//     included; the material the real, deflected tool removed is not known to the controller.
// Each tooth tip at angle alpha from the feed direction cuts the chip h = c cos(alpha) (the
// circular-path chip), so the mean is N/(2 pi) times the integral over the engaged angles of the
// tooth force, taken by the midpoint rule on `angles` cells over the front half, the cells where
// the engagement starts or ends cut at the boundary (found by bisection). The helix lag of
// each disc averages out over a revolution; it only lengthens the edge (edge_per = edge_length).
// The tool axis is taken along the workpiece normal (the 2.5-D cut). Nothing allocates in force().
#include <Eigen/Dense>
#include <vector>

#include "control/trajectory.hpp"
#include "milling/forces.hpp"

namespace robomill::control {

struct CutPrediction {
  milling::CuttingLaw law;
  double radius = 0;       // m
  int teeth = 0;
  double helix_angle = 0;  // rad
  milling::Rotation rotation = milling::Rotation::clockwise;  // seen from the workpiece's +z
  double spindle_speed = 0;  // rad/s
  Eigen::Vector3d box = Eigen::Vector3d::Zero();  // lx, ly, lz: [0, lx] x [-ly, 0] x [-lz, 0], m
  Eigen::Matrix3d workpiece_rotation = Eigen::Matrix3d::Identity();  // the workpiece axes in ground
  Eigen::Vector3d workpiece_origin = Eigen::Vector3d::Zero();      // in ground, m
  int angles = 720;        // midpoint-rule angles over the tool's front half
};

// The mean force (N, on the tool, in the axes (feed, left of the feed, workpiece +z)) of a tool at
// `depth` (m) and feed per tooth `c` (m) in a straight cut through a band of lateral offsets [s_low, s_high] (m, left of the feed positive):
// a slot is [-R, R]; down-milling with a clockwise tool and radial depth b, [-R, -R + b]
// (the material on the right of the feed).
Eigen::Vector3d mean_force_in_band(const CutPrediction& cut, double c, double depth, double s_low, double s_high);

class PredictedCuttingForce {
 public:
  // Throws UserError for a cut it cannot predict (no teeth, radius or spindle speed).
  PredictedCuttingForce(const CutPrediction& cut, const LineTrajectory& trajectory);
  // The predicted mean force on the tool at time t (ground axes, N).
  Eigen::Vector3d force(double t) const;
  // What force(t) used (workpiece frame): the nominal tool tip, feed per tooth (m), depth (m).
  struct Engagement {
    Eigen::Vector3d tip = Eigen::Vector3d::Zero();
    Eigen::Vector2d feed = Eigen::Vector2d::UnitX();
    double feed_per_tooth = 0, depth = 0;
  };
  Engagement engagement(double t) const;

 private:
  // The moves below the top face whose swept disc can reach the tool at `tip` (workpiece frame),
  // `elapsed` s after the motion started, the move under way cut at the tool.
  void gather(const Eigen::Vector3d& tip, double elapsed) const;
  // Whether the point p (top-face plane, workpiece frame) was swept by those moves.
  bool swept(const Eigen::Vector2d& p) const;
  CutPrediction cut_;
  const LineTrajectory& trajectory_;
  mutable std::vector<ToolpathSegment> near_;
};

}  // namespace robomill::control
