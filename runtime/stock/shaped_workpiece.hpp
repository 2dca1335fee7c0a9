#pragma once
// The dexel workpiece of a planar `robomill mill` cut for every tool of stock/dexel_cut.hpp's
// general edge model: a flat, ball or bull-nose end mill whose axis is held at a lead and a tilt
// against the feed direction (docs/milling.md), with its end teeth. The tip follows the modal
// tool's output frame plus the path in x, y; its height puts the tool's lowest point `axial_depth`
// below the top face. A tool without centre cutting that would have to cut at its centre ends
// the run (stock::CutRefused, rows kept).
#include <memory>

#include "stock/workpiece.hpp"

namespace robomill::stock {

struct ShapedTool {
  EndMill shape;
  bool centre_cutting = true;
  double lead = 0, tilt = 0;  // rad (lead_tilt_axis)
};

// The tip's height above the tool's lowest point for a tool of this shape on axis w (unit, w.z > 0).
double tip_above_lowest_point(const EndMill& shape, const Eigen::Vector3d& w);

// The stock is the workpiece prism from twice the cut's depth (and the tool's radius, for a tilted
// tool) below the top face to the top face, in cells of `resolution` (m).
std::unique_ptr<Workpiece> make_shaped_dexel_workpiece(const Model& model, const PlanarCut& cut, const ShapedTool& tool,
                                                       double resolution, double spindle_angle0 = 0);

}  // namespace robomill::stock
