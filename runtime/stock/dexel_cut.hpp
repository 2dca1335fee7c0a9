#pragma once
// Cutting on the dexel stock (issue 22, stage 2): the teeth remove what each swept since the
// previous accepted step, and the cutting force comes from the chip each edge element meets in
// the stock, so that, as on the layered surface, the chip (and regeneration) is what the previous
// teeth left. Flat, ball and bull-nose end mills, the tool axis in any direction (docs/stock.md).
//
// Two paths share this interface. A flat end mill whose axis is +z keeps the row-aligned model
// below (fast, checked against the layered surface). Every other tool or axis (and the flat one's
// end teeth) uses the general edge model: edge elements along the whole cutting edge in the local
// edge frame of Lee & Altintas (1996): the end edge (flat and bull: radial elements on the end face
// from the centre, kappa = 0), the corner (ball: the hemisphere, bull: the torus, angular elements
// d kappa), the flank (axial discs, kappa = 90 deg); kappa is the axial immersion angle, between
// the tool axis and the edge's outward surface normal n. Element width db = r_c d kappa on the
// corner (the edge length along the meridian, dz / sin kappa), dr on the end edge, dz on the flank.
// Chip: as below, read along the grid line closest to n through the element's point, bilinear
// over the four lines around it. Force on the tool: -Ft t - Fr n + Fa b, t the cutting velocity's
// direction, b = n x (w x u) (+w on the flank, radially out on the end edge).
//
// Flat, +z: the flank is split into axial discs, one per z cell of the stock (disc k spans
// the k-th cell row), so a disc's chip is read from the lines of its own row. Chip of tooth j on
// disc k: the tooth's edge point P at the tool radius, its outward normal n (radial); on the two
// lines of the row along the axis of the grid closest to n that bracket P, the material inside the
// tool's solid adjacent to where the line enters it on P's side (the exact segment end: a chip of
// 0.05 mm is half a 0.1 mm cell, so a cell's membership would not do), times |n_k| (the length
// along the line projected on the normal), interpolated linearly between the two lines.
// Force convention (milling/forces.hpp, seed Eq. 5): on the tool, -Ft along the cutting velocity,
// -Fr along n, +Fa along the axis from the tip to the spindle; Ft = Ktc h db + Kte dS w and alike,
// dS the disc thickness (edge per axial depth) or its helical length (edge per edge length), w the
// edge ramp of CuttingLaw.
#include <Eigen/Dense>
#include <stdexcept>
#include <string>
#include <vector>

#include "milling/forces.hpp"
#include "stock/dexel.hpp"

namespace robomill::stock {

// A cut the stock's model refuses during a run (a plunge of a tool without centre cutting): the
// run loop ends there, keeps its rows and reports it (exit 3), not as chatter.
class CutRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DexelCutter {
  EndMill shape;
  milling::Tool teeth;  // tooth angles, helix, rotation (its discs are not used)
  double lag_per_height = 0;  // rad/m, the helix's lag of the edge behind its tip: tan(helix) / R
  // Whether the end teeth reach the tool's centre: a tool without cannot plunge or ramp
  // (needs_centre_cutting says when a move would need it; the run loops refuse it).
  bool centre_cutting = true;
};

// Throws UserError for what this cut does not represent yet (runout) and a bad shape.
DexelCutter make_dexel_cutter(const EndMill& shape, const milling::ToolGeometry& geometry, bool centre_cutting = true);

// The reference directions of the tool frame for an axis w (unit): e1 is +x turned by the
// smallest rotation that takes +z to w (so e1 = x, e2 = y for the vertical tool), e2 = w x e1.
// Tooth angles (edge_angle) are counter-clockwise about w from e1.
void tool_frame(const Eigen::Vector3d& w, Eigen::Vector3d& e1, Eigen::Vector3d& e2);

// The tool axis of a lead and a tilt angle (rad) for a feed direction `feed` in the x-y plane:
// lead turns the axis towards the feed (the spindle ahead of the tip), tilt towards the feed's
// left (z x feed). w = sin(lead) cos(tilt) f + sin(tilt) (z x f) + cos(lead) cos(tilt) z.
Eigen::Vector3d lead_tilt_axis(const Eigen::Vector2d& feed, double lead, double tilt);

// Angle (counter-clockwise from +x) of tooth j's edge at height h above the tip at spindle angle theta.
inline double edge_angle(const DexelCutter& c, int j, double h, double theta) {
  return c.teeth.direction * (theta + c.teeth.tooth_angle[size_t(j)] - c.lag_per_height * h);
}

// Removes what every tooth's edge swept while the spindle turned from theta0 (tip at tip0) to
// theta1 (tip1): the wedges of the tool's solid between each tooth's edge positions, in sub-steps
// of at most max_angle_step with the tip interpolated, each starting `overlap` early (no slivers
// between consecutive wedges). The tool axis is +z.
void remove_swept_by_teeth(DexelStock& stock, const DexelCutter& cutter, double theta0, const Eigen::Vector3d& tip0,
                           double theta1, const Eigen::Vector3d& tip1, double max_angle_step = M_PI / 90,
                           double overlap = 0.2 * M_PI / 180);
// The same for any axis: the pose (tip and axis) interpolated between pose0 and pose1 (the axis
// normalized); the wedges are bounded by the teeth's helicoids about the axis.
void remove_swept_by_teeth(DexelStock& stock, const DexelCutter& cutter, double theta0, const ToolPose& pose0,
                           double theta1, const ToolPose& pose1, double max_angle_step = M_PI / 90,
                           double overlap = 0.2 * M_PI / 180);

// One element of the cutting edge (the general model), in the tool frame.
struct EdgeElement {
  double h = 0;      // m, height of its centre above the tip along the axis
  double r = 0;      // m, its distance from the axis
  double kappa = 0;  // rad, axial immersion: the angle between the axis and its outward normal
  double db = 0;     // m, chip width (the edge's length across the chip flow)
  double dS = 0;     // m, the helical edge's length (db on the end edge)
  int part = 0;      // 0 end edge, 1 corner (ball or torus), 2 flank
};
// The elements of the general model for a stock cell of `size` (m; element widths of at most it).
std::vector<EdgeElement> edge_elements(const DexelCutter& cutter, double size);

struct DexelChips {
  // Row-aligned model (flat, +z): teeth x stock z rows. General model: teeth x `elements`.
  Eigen::MatrixXd chip;  // m
  std::vector<EdgeElement> elements;  // filled by the general model (once for a stock): one DexelChips a cutter
  double element_size = 0;
};

// Force of the stock on the tool (N, stock axes) with the tip at `tip` (axis +z) at spindle angle
// theta; fills chips.chip. A flat end mill: the row-aligned flank model (no end teeth); a ball or
// bull nose: the general model.
Eigen::Vector3d dexel_cutting_force(const DexelStock& stock, const DexelCutter& cutter, const milling::CuttingLaw& law,
                                    double theta, const Eigen::Vector3d& tip, DexelChips& chips);
// The general model at any pose, every shape, the end teeth included (a flat end mill's too).
Eigen::Vector3d dexel_cutting_force(const DexelStock& stock, const DexelCutter& cutter, const milling::CuttingLaw& law,
                                    double theta, const ToolPose& pose, DexelChips& chips);

// Whether the tool at `pose` has material on its axis inside its solid just above the tip
// (thicker than the stock's tolerance): the end teeth would have to cut at the centre, as in a
// plunge or a ramp. Call before the step's sweep is removed.
bool needs_centre_cutting(const DexelStock& stock, const DexelCutter& cutter, const ToolPose& pose);

}  // namespace robomill::stock
