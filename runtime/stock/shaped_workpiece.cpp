#include "stock/shaped_workpiece.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/error.hpp"
#include "stock/stock_output.hpp"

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

class ShapedDexelWorkpiece : public Workpiece {
 public:
  ShapedDexelWorkpiece(const Model& model, const PlanarCut& cut, const ShapedTool& tool, double resolution, double angle0)
      : model_(model),
        data_(model),
        cut_(cut),
        tool_(tool),
        cutter_(make_dexel_cutter(tool.shape, cut.tool, tool.centre_cutting)),
        // deep enough for the tool's lowest point and, tilted, the ellipse of its end below it
        stock_(cut.workpiece, -(2 * cut.axial_depth + (tool.lead != 0 || tool.tilt != 0 ? tool.shape.radius : 0)), 0,
               Eigen::Vector3d(resolution, resolution, cut.axial_depth / std::ceil(cut.axial_depth / resolution - 1e-9))),
        angle0_(angle0) {
    if (cut.tool_frame < 0 || cut.tool_frame >= model.nout)
      throw UserError("model " + model.name + " has no output frame " + std::to_string(cut.tool_frame));
    for (int i : cut.force_inputs)
      if (i < 0 || i >= model.nu) throw UserError("model " + model.name + " has no input " + std::to_string(i));
    if (!(cut.spindle_speed > 0)) throw UserError("spindle speed must be positive");
    if (std::abs(cutter_.teeth.radius - tool.shape.radius) > 1e-12 * tool.shape.radius)
      throw UserError("the tool's diameter and its shape's radius differ");
  }
  void start(double t, const VectorXd& q, const VectorXd& qd) override {
    accepted_t_ = t;
    accepted_pose_ = pose(t, q, qd);
    if (material_inside(stock_, tool_.shape, accepted_pose_)) {
      char text[300];
      std::snprintf(text, sizeof text,
                    "the tool starts in the material at x = %.4g mm, y = %.4g mm: a `mill` path stays at one depth "
                    "(no plunge into the part): start the path outside the workpiece",
                    accepted_pose_.tip.x() * 1e3, accepted_pose_.tip.y() * 1e3);
      throw UserError(text);
    }
    accepted_force_ = dexel_cutting_force(stock_, cutter_, cut_.law, angle(t), accepted_pose_, chips_);
    accepted_chip_ = chips_.chip.size() > 0 ? chips_.chip.maxCoeff() : 0.0;
  }
  void evaluate(double t, const VectorXd& q, const VectorXd& qd, VectorXd& u) override {
    const ToolPose p = pose(t, q, qd);
    // the accepted state's force is the one it was integrated with (milling/process.cpp says why)
    const Vector3d F = t == accepted_t_ && p.tip == accepted_pose_.tip && p.axis == accepted_pose_.axis
                           ? accepted_force_
                           : dexel_cutting_force(stock_, cutter_, cut_.law, angle(t), p, chips_);
    for (int i = 0; i < 3; ++i) u[cut_.force_inputs[size_t(i)]] = F[i];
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
    accepted_force_ = dexel_cutting_force(stock_, cutter_, cut_.law, angle(t), p, chips_);
    accepted_chip_ = chips_.chip.size() > 0 ? chips_.chip.maxCoeff() : 0.0;
    remove_swept_by_teeth(stock_, cutter_, angle(accepted_t_), accepted_pose_, angle(t), p);
    accepted_t_ = t;
    accepted_pose_ = p;
  }
  const Vector3d& accepted_force() const override { return accepted_force_; }
  const Vector3d& accepted_centre() const override { return accepted_pose_.tip; }
  double removed_volume() const override { return stock_.removed_volume(); }
  long failed_updates() const override { return 0; }
  double max_chip_thickness() const override { return accepted_chip_; }
  bool spatial() const override { return false; }
  void write_outputs(const std::string& dir) const override {
    write_stock_stl(stock_, (std::filesystem::path(dir) / "stock.stl").string());
    write_stock_height_csv(stock_, (std::filesystem::path(dir) / "stock_height.csv").string());
  }

 private:
  double angle(double t) const { return angle0_ + cut_.spindle_speed * t; }
  // The feed direction from the nominal path (the last one while the path stands still).
  Vector2d feed(double t) {
    const double dt = 1e-4 / (2 * M_PI) * (2 * M_PI / cut_.spindle_speed);  // 1e-4 of a revolution
    const Vector2d d = cut_.path.position(t + dt) - cut_.path.position(t - dt);
    if (d.norm() > 1e-15) feed_ = d.normalized();
    return feed_;
  }
  ToolPose pose(double t, const VectorXd& q, const VectorXd& qd) {
    compute_output_poses(model_, data_, t, q, qd);
    ToolPose p;
    p.axis = tool_.lead == 0 && tool_.tilt == 0 ? Vector3d::UnitZ() : lead_tilt_axis(feed(t), tool_.lead, tool_.tilt);
    Vector3d c = data_.output_position.col(cut_.tool_frame);
    c.head<2>() += cut_.path.position(t);
    c.z() = -cut_.axial_depth + tip_above_lowest_point(tool_.shape, p.axis);  // planar: the cut's depth
    p.tip = c;
    return p;
  }
  const Model& model_;
  Data data_;
  PlanarCut cut_;
  ShapedTool tool_;
  DexelCutter cutter_;
  DexelStock stock_;
  DexelChips chips_;
  double angle0_ = 0, accepted_t_ = 0, accepted_chip_ = 0;
  Vector2d feed_ = Vector2d::UnitX();
  ToolPose accepted_pose_;
  Vector3d accepted_force_ = Vector3d::Zero();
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
