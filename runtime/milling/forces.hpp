#pragma once
// Cutting forces of a milling tool (seed Eqs. 4-5; Altintas, Manufacturing Automation ch. 2;
// Engin & Altintas 2001). The chip thickness of each tooth on each axial disc comes from the
// workpiece surface and the actual tool centre, so the feed follows the real tool motion.
#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "milling/surface.hpp"

namespace robomill::milling {


// Rotation of the spindle seen from +z (x to the right, y up). Altintas' convention is clockwise.
enum class Rotation { clockwise, counter_clockwise };

struct ToolGeometry {
  double diameter = 0.01;             // m
  std::vector<double> pitch_angles;   // rad, angle from tooth j to tooth j+1; empty: uniform
  int teeth = 2;
  double helix_angle = 0.0;           // rad
  double runout_offset = 0.0;         // m, tool axis offset from the spindle axis
  double runout_angle = 0.0;          // rad, direction of the offset relative to tooth 0
  Rotation rotation = Rotation::clockwise;
};

// Constant description of the tool as discretized for one axial depth of cut.
struct Tool {
  double radius = 0;
  int teeth = 0;
  std::vector<double> tooth_angle;  // rad, position of tooth j on the bottom disc, tooth 0 at 0
  double helix_angle = 0;
  double runout_offset = 0, runout_angle = 0;
  double direction = -1;  // +1 counter-clockwise, -1 clockwise
  double axial_depth = 0;
  int discs = 0;
  double disc_thickness = 0;        // m (db of Eq. 4)
  double edge_length = 0;           // m, helical edge length per disc (dS of Eq. 4)
  std::vector<double> disc_height;  // m, centre of disc k above the tool tip
  std::vector<double> disc_lag;     // rad, helix lag of disc k behind the bottom disc
  // Unit vector of tooth j on disc k at spindle angle 0 (index k * teeth + j): a tooth's radial
  // direction at any angle is this turned by direction * theta, one sine and cosine per spindle
  // angle instead of one per tooth and disc.
  std::vector<Eigen::Vector2d> tooth_offset;
};

// Validates the geometry (throws UserError) and splits the axial depth into discs no thicker than
// max_disc_thickness.
Tool make_tool(const ToolGeometry& geometry, double axial_depth, double max_disc_thickness);

// What the edge coefficients are per: the seed's Eq. 4 multiplies them by the helical edge length
// dS = db / cos(beta); coefficients identified from mean forces (Altintas' book and its tables)
// are per axial depth db, 1 / cos(beta) smaller for the same force (15.5 % at 30 deg).
enum class EdgeMeasure { axial_depth, edge_length };

// Eq. 4: shear (N/m^2) and edge (N/m) coefficients.
struct CuttingLaw {
  double Ktc = 0, Krc = 0, Kac = 0;
  double Kte = 0, Kre = 0, Kae = 0;
  EdgeMeasure edge_per = EdgeMeasure::axial_depth;
  // The edge force of a tooth phases in over the first edge_ramp of chip thickness (and fades out
  // with the chip where the tip leaves through a surface), so the force is continuous in the tool
  // position: a full edge force switching on at h = 0 made Newton cycle. The ramp has the mean of
  // the full force (forces.cpp), so steady cutting keeps the closed-form mean forces.
  double edge_ramp = 1e-6;  // m, above the chord sag of the swept surface (R d^2 / 8: 0.19 um at 1 deg)
};

// Angle (ground frame, counter-clockwise from +x) of tooth j on disc k at spindle angle theta
// (theta grows with time in the direction of rotation).
inline double tooth_direction(const Tool& tool, int j, int k, double spindle_angle) {
  return tool.direction * (spindle_angle + tool.tooth_angle[j] - tool.disc_lag[k]);
}

// Unit radial vector of tooth j on disc k, given (cos, sin) of direction * spindle_angle: the
// tooth's offset turned by it (equal to the cosine and sine of tooth_direction to round-off).
inline Eigen::Vector2d tooth_radial(const Tool& tool, int j, int k, const Eigen::Vector2d& turn) {
  const Eigen::Vector2d& o = tool.tooth_offset[size_t(k) * tool.teeth + j];
  return Eigen::Vector2d(turn.x() * o.x() - turn.y() * o.y(), turn.y() * o.x() + turn.x() * o.y());
}

// Centre of the tool on the workpiece plane once runout is applied.
inline Eigen::Vector2d runout_centre(const Tool& tool, double spindle_angle,
                                     const Eigen::Vector2d& spindle_centre) {
  if (tool.runout_offset == 0) return spindle_centre;
  double a = tool.direction * (spindle_angle + tool.runout_angle);
  return spindle_centre + tool.runout_offset * Eigen::Vector2d(std::cos(a), std::sin(a));
}

struct ForceWorkspace {
  explicit ForceWorkspace(const Tool& tool);
  Eigen::MatrixXd chip_thickness;   // teeth x discs, m (0 when the tooth is out of the material)
  Eigen::Matrix3d dforce_dcentre;   // d(F)/d(tool centre), N/m (z column is zero: 2.5D)
  std::vector<int> candidates;      // surface edges near the tool
  // With `freeze`, every call at the spindle angle of the first call re-uses the edges that call
  // hit, so the force is smooth over the trial states of one integrator step (the surface is a
  // polyline: its kinks would otherwise make the force jump by a fraction of a percent).
  bool freeze = false;
  double frozen_angle = std::nan("");
  std::vector<ChipHit> frozen;      // teeth x discs, column-major
  // Fraction of each disc's thickness in the material (a tool whose tip height varies, milling in
  // space); empty: every disc fully.
  std::vector<double> engagement;
};

// Force of the workpiece on the tool (N, ground frame) at spindle angle theta with the spindle axis
// at tool_centre. No side effects on the surface; fills ws.chip_thickness and ws.dforce_dcentre.
Eigen::Vector3d cutting_force(const Tool& tool, const CuttingLaw& law, const Surface& surface,
                              double spindle_angle, const Eigen::Vector3d& tool_centre,
                              ForceWorkspace& ws);

}  // namespace robomill::milling
