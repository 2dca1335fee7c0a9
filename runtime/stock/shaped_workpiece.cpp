#include "stock/shaped_workpiece.hpp"

#include <cmath>
#include <cstdio>

#include "core/error.hpp"

namespace robomill::stock {
namespace {
using Eigen::Vector2d;
using Eigen::Vector3d;
using Eigen::VectorXd;

// Whether any line of the stock runs through material inside the tool at `pose`.
bool material_inside(const DexelStock& stock, const EndMill& shape, const ToolPose& pose) {
  Vector3d lo, hi;
  bounding_box(shape, pose, lo, hi);
  const DexelGrid& g = stock.grid(2);
  const Vector3d& c = stock.cell();
  const int i0 = std::max(0, int(std::floor((lo.x() - stock.lower().x()) / c.x())));
  const int i1 = std::min(g.nu - 1, int(std::floor((hi.x() - stock.lower().x()) / c.x())));
  const int j0 = std::max(0, int(std::floor((lo.y() - stock.lower().y()) / c.y())));
  const int j1 = std::min(g.nv - 1, int(std::floor((hi.y() - stock.lower().y()) / c.y())));
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      double t0, t1;
      const Vector3d o(stock.centre(0, i), stock.centre(1, j), 0);
      if (!line_interval(shape, pose, o, 2, t0, t1)) continue;
      for (const Segment& s : g.line[size_t(i) + size_t(g.nu) * j])
        if (std::min(s.hi, t1) - std::max(s.lo, t0) > stock.tolerance()) return true;
    }
  return false;
}

class ShapedDexelWorkpiece : public DexelWorkpieceBase {
 public:
  ShapedDexelWorkpiece(const Model& model, const PlanarCut& cut, const ShapedTool& tool, double resolution, double angle0)
      : DexelWorkpieceBase(
            model, cut.tool_frame, cut.force_inputs, make_dexel_cutter(tool.shape, cut.tool, tool.centre_cutting),
            // deep enough for the tool's lowest point and, tilted, the ellipse of its end below it
            DexelStock(cut.workpiece, -(2 * cut.axial_depth + (tool.lead != 0 || tool.tilt != 0 ? tool.shape.radius : 0)), 0,
                       Vector3d(resolution, resolution, cut.axial_depth / std::ceil(cut.axial_depth / resolution - 1e-9)))),
        cut_(cut),
        tool_(tool),
        angle0_(angle0) {
    if (!(cut.spindle_speed > 0)) throw UserError("spindle speed must be positive");
    if (std::abs(cutter_.teeth.radius - tool.shape.radius) > 1e-12 * tool.shape.radius)
      throw UserError("the tool's diameter and its shape's radius differ");
  }
  void start(double t, const VectorXd& q, const VectorXd& qd) override {
    const ToolPose p = pose(t, q, qd);
    if (material_inside(stock_, tool_.shape, p)) {
      char text[300];
      std::snprintf(text, sizeof text,
                    "the tool starts in the material at x = %.4g mm, y = %.4g mm: a `mill` path stays at one depth "
                    "(no plunge into the part): start the path outside the workpiece",
                    p.tip.x() * 1e3, p.tip.y() * 1e3);
      throw UserError(text);
    }
    set_accepted(t, p, force(t, p));
  }
  void accept(double t, const VectorXd& q, const VectorXd& qd) override {
    const ToolPose p = pose(t, q, qd);
    if (!cutter_.centre_cutting && needs_centre_cutting(stock_, cutter_, p)) {
      char text[400];
      std::snprintf(text, sizeof text,
                    "at t = %.6g s the tool (centre_cutting = false) would cut at its centre at x = %.4g mm, y = %.4g "
                    "mm: its end teeth do not reach the axis (a lead that puts the end face in the cut, or a plunge)",
                    t, p.tip.x() * 1e3, p.tip.y() * 1e3);
      throw CutRefused(text);
    }
    const Vector3d F = force(t, p);
    remove_swept_by_teeth(stock_, cutter_, angle(accepted_t_), accepted_pose_, angle(t), p);
    set_accepted(t, p, F);
  }
  bool spatial() const override { return false; }

 private:
  double angle(double t) const { return angle0_ + cut_.spindle_speed * t; }
  // The feed direction from the nominal path (the last one while the path stands still).
  Vector2d feed(double t) {
    const double dt = 1e-4 / (2 * M_PI) * (2 * M_PI / cut_.spindle_speed);  // 1e-4 of a revolution
    const Vector2d d = cut_.path.position(t + dt) - cut_.path.position(t - dt);
    if (d.norm() > 1e-15) feed_ = d.normalized();
    return feed_;
  }
  ToolPose pose(double t, const VectorXd& q, const VectorXd& qd) override {
    compute_output_poses(model_, data_, t, q, qd);
    ToolPose p;
    p.axis = tool_.lead == 0 && tool_.tilt == 0 ? Vector3d::UnitZ() : lead_tilt_axis(feed(t), tool_.lead, tool_.tilt);
    Vector3d c = data_.output_position.col(tool_frame_);
    c.head<2>() += cut_.path.position(t);
    c.z() = -cut_.axial_depth + tip_above_lowest_point(tool_.shape, p.axis);  // planar: the cut's depth
    p.tip = c;
    return p;
  }
  Vector3d force(double t, const ToolPose& p) override {
    return dexel_cutting_force(stock_, cutter_, cut_.law, angle(t), p, chips_);
  }
  PlanarCut cut_;
  ShapedTool tool_;
  double angle0_ = 0;
  Vector2d feed_ = Vector2d::UnitX();
};
}  // namespace

double tip_above_lowest_point(const EndMill& shape, const Vector3d& w) {
  // the lowest point of the corner's core circle (radius R - r_c at r_c up the axis), less r_c
  const double rc = shape.corner_radius, a = shape.radius - rc;
  const double side = std::sqrt(std::max(0.0, 1 - w.z() * w.z()));
  return rc + a * side - rc * w.z();
}

std::unique_ptr<Workpiece> make_shaped_dexel_workpiece(const Model& model, const PlanarCut& cut, const ShapedTool& tool,
                                                       double resolution, double spindle_angle0) {
  return std::make_unique<ShapedDexelWorkpiece>(model, cut, tool, resolution, spindle_angle0);
}

}  // namespace robomill::stock
