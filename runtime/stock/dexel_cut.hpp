#pragma once
// Cutting on the dexel stock (issue 22, stage 2, first part): the teeth remove what each swept
// since the previous accepted step, and the cutting force comes from the chip each edge element
// meets in the stock, so that, as on the layered surface, the chip (and regeneration) is what the
// previous teeth left. Scope so far: a flat end mill whose axis is the stock's z axis (the
// workpiece normal); other shapes and tilted axes are refused here (the geometry of
// stock/dexel.hpp handles them, the tooth sweeps and chips here do not yet).
//
// Edge elements: the flank is split into axial discs, one per z cell of the stock (disc k spans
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
#include <vector>

#include "milling/forces.hpp"
#include "stock/dexel.hpp"

namespace robomill::stock {

struct DexelCutter {
  EndMill shape;
  milling::Tool teeth;  // tooth angles, helix, rotation (its discs are not used)
  double lag_per_height = 0;  // rad/m, the helix's lag of the edge behind its tip: tan(helix) / R
};

// Throws UserError for what this cut does not represent yet (a ball or bull nose, runout).
DexelCutter make_dexel_cutter(const EndMill& shape, const milling::ToolGeometry& geometry);

// Angle (counter-clockwise from +x) of tooth j's edge at height h above the tip at spindle angle theta.
inline double edge_angle(const DexelCutter& c, int j, double h, double theta) {
  return c.teeth.direction * (theta + c.teeth.tooth_angle[size_t(j)] - c.lag_per_height * h);
}

// Removes what every tooth's edge swept while the spindle turned from theta0 (tip at tip0) to
// theta1 (tip1): the wedges of the tool's solid between each tooth's edge positions, in sub-steps
// of at most max_angle_step with the tip interpolated, each starting `overlap` early (no slivers
// between consecutive wedges). The tool axis must be +z.
void remove_swept_by_teeth(DexelStock& stock, const DexelCutter& cutter, double theta0, const Eigen::Vector3d& tip0,
                           double theta1, const Eigen::Vector3d& tip1, double max_angle_step = M_PI / 90,
                           double overlap = 0.2 * M_PI / 180);

struct DexelChips {
  Eigen::MatrixXd chip;  // teeth x stock z rows, m
};

// Force of the stock on the tool (N, stock axes) with the tip at `tip` (axis +z) at spindle angle
// theta; fills chips.chip.
Eigen::Vector3d dexel_cutting_force(const DexelStock& stock, const DexelCutter& cutter, const milling::CuttingLaw& law,
                                    double theta, const Eigen::Vector3d& tip, DexelChips& chips);

}  // namespace robomill::stock
