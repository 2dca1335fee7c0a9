#include "stock/workpiece.hpp"

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <filesystem>

#include "core/error.hpp"
#include "integrators/generalized_alpha.hpp"
#include "stock/stock_output.hpp"

namespace robomill::stock {
namespace {
using Eigen::Vector3d;
using Eigen::VectorXd;

class LayeredWorkpiece : public Workpiece {
 public:
  LayeredWorkpiece(const Model& model, const PlanarCut& cut, double cell_size, const milling::ProcessSettings& settings,
                   const std::vector<std::vector<Eigen::Vector2d>>& regions)
      : tool_(milling::make_tool(cut.tool, cut.axial_depth, cut.max_disc_thickness)),
        surface_(cut.workpiece, tool_.discs, cell_size > 0 ? cell_size : tool_.radius / 4) {
    milling::EraseWorkspace ews;
    for (const auto& region : regions)
      for (int k = 0; k < tool_.discs; ++k) surface_.erase(k, region, ews);
    for (int k = 0; k < tool_.discs; ++k) initial_area_ += surface_.area(k);
    process_ = std::make_unique<milling::MillingProcess>(model, cut.tool_frame, cut.force_inputs, tool_, cut.law,
                                                         surface_, cut.spindle_speed, cut.path, settings);
  }
  void start(double t, const VectorXd& q, const VectorXd& qd) override { process_->start(t, q, qd); }
  void evaluate(double t, const VectorXd& q, const VectorXd& qd, VectorXd& u) override { process_->evaluate(t, q, qd, u); }
  bool input_jacobians(double t, const VectorXd& q, const VectorXd& qd, Eigen::MatrixXd& a, Eigen::MatrixXd& b) override {
    return process_->input_jacobians(t, q, qd, a, b);
  }
  void accept(double t, const VectorXd& q, const VectorXd& qd) override { process_->accept(t, q, qd); }
  const Vector3d& accepted_force() const override { return process_->accepted_force(); }
  const Vector3d& accepted_centre() const override { return process_->accepted_centre(); }
  double removed_volume() const override {
    double area = 0;
    for (int k = 0; k < tool_.discs; ++k) area += surface_.area(k);
    return (initial_area_ - area) * tool_.disc_thickness;
  }
  long failed_updates() const override { return surface_.failed_erasures(); }
  double max_chip_thickness() const override { return process_->force_workspace().chip_thickness.maxCoeff(); }
  bool spatial() const override { return false; }
  void write_outputs(const std::string& dir) const override {
    milling::write_surface_csv(surface_, (std::filesystem::path(dir) / "surface.csv").string());
  }

 private:
  milling::Tool tool_;
  milling::Surface surface_;
  double initial_area_ = 0;
  std::unique_ptr<milling::MillingProcess> process_;
};

class DexelWorkpiece : public DexelWorkpieceBase {
 public:
  DexelWorkpiece(const Model& model, const PlanarCut& cut, double resolution, double angle0)
      : DexelWorkpieceBase(
            model, cut.tool_frame, cut.force_inputs,
            // the flutes up to the top face: the solid over the cut's depth is all that cuts
            make_dexel_cutter(make_end_mill(EndShape::flat, 0.5 * cut.tool.diameter, 0, cut.axial_depth), cut.tool),
            DexelStock(cut.workpiece, -2 * cut.axial_depth, 0,
                       Vector3d(resolution, resolution, cut.axial_depth / std::ceil(cut.axial_depth / resolution - 1e-9)))),
        cut_(cut),
        angle0_(angle0) {
    if (!(cut.spindle_speed > 0)) throw UserError("spindle speed must be positive");
  }
  void start(double t, const VectorXd& q, const VectorXd& qd) override {
    const ToolPose p = pose(t, q, qd);
    // a tool starting in the material would cut its whole footprint at once: the flat end mill's
    // end teeth (plunging) are not modelled on the stock yet
    const Vector3d& c = p.tip;
    const int ix = int(std::floor((c.x() - stock_.lower().x()) / stock_.cell().x()));
    const int iy = int(std::floor((c.y() - stock_.lower().y()) / stock_.cell().y()));
    if (ix >= 0 && iy >= 0 && ix < stock_.cells(0) && iy < stock_.cells(1) && stock_.height(ix, iy) > c.z() + stock_.tolerance()) {
      char text[300];
      std::snprintf(text, sizeof text,
                    "the tool starts in the material at x = %.4g mm, y = %.4g mm: the dexel stock's cut has no "
                    "plunge (end teeth) model yet: start the path outside the workpiece",
                    c.x() * 1e3, c.y() * 1e3);
      throw UserError(text);
    }
    set_accepted(t, p, force(t, p));
  }
  void accept(double t, const VectorXd& q, const VectorXd& qd) override {
    const ToolPose p = pose(t, q, qd);
    const Vector3d F = force(t, p);
    remove_swept_by_teeth(stock_, cutter_, angle(accepted_t_), accepted_pose_.tip, angle(t), p.tip);
    set_accepted(t, p, F);
  }
  bool spatial() const override { return false; }

 private:
  double angle(double t) const { return angle0_ + cut_.spindle_speed * t; }
  ToolPose pose(double t, const VectorXd& q, const VectorXd& qd) override {
    compute_output_poses(model_, data_, t, q, qd);
    ToolPose p;
    p.tip = data_.output_position.col(tool_frame_);
    p.tip.head<2>() += cut_.path.position(t);
    p.tip.z() = -cut_.axial_depth;  // planar: the tool's height is the cut's
    return p;
  }
  Vector3d force(double t, const ToolPose& p) override {
    return dexel_cutting_force(stock_, cutter_, cut_.law, angle(t), p.tip, chips_);
  }
  PlanarCut cut_;
  double angle0_ = 0;
};
}  // namespace

DexelWorkpieceBase::DexelWorkpieceBase(const Model& model, int tool_frame, const std::array<int, 3>& force_inputs,
                                       DexelCutter cutter, DexelStock stock)
    : model_(model),
      data_(model),
      tool_frame_(tool_frame),
      force_inputs_(force_inputs),
      cutter_(std::move(cutter)),
      stock_(std::move(stock)) {
  if (tool_frame < 0 || tool_frame >= model.nout)
    throw UserError("model " + model.name + " has no output frame " + std::to_string(tool_frame));
  for (int i : force_inputs)
    if (i < 0 || i >= model.nu) throw UserError("model " + model.name + " has no input " + std::to_string(i));
}

void DexelWorkpieceBase::evaluate(double t, const VectorXd& q, const VectorXd& qd, VectorXd& u) {
  const ToolPose p = pose(t, q, qd);
  // the accepted state's force is the one it was integrated with (milling/process.cpp says why)
  const Vector3d F = t == accepted_t_ && p.tip == accepted_pose_.tip && p.axis == accepted_pose_.axis ? accepted_force_
                                                                                                      : force(t, p);
  for (int i = 0; i < 3; ++i) u[force_inputs_[size_t(i)]] = F[i];
}

void DexelWorkpieceBase::set_accepted(double t, const ToolPose& p, const Vector3d& F) {
  accepted_t_ = t;
  accepted_pose_ = p;
  accepted_force_ = F;
  accepted_chip_ = chips_.chip.size() > 0 ? chips_.chip.maxCoeff() : 0.0;
}

void DexelWorkpieceBase::write_outputs(const std::string& dir) const {
  write_stock_stl(stock_, (std::filesystem::path(dir) / "stock.stl").string());
  write_stock_height_csv(stock_, (std::filesystem::path(dir) / "stock_height.csv").string());
}

std::unique_ptr<Workpiece> make_layered_workpiece(const Model& model, const PlanarCut& cut, double cell_size,
                                                  const milling::ProcessSettings& settings,
                                                  const std::vector<std::vector<Eigen::Vector2d>>& regions) {
  return std::make_unique<LayeredWorkpiece>(model, cut, cell_size, settings, regions);
}

std::unique_ptr<Workpiece> make_dexel_workpiece(const Model& model, const PlanarCut& cut, double resolution,
                                                double spindle_angle0) {
  return std::make_unique<DexelWorkpiece>(model, cut, resolution, spindle_angle0);
}

namespace {
// The robot's layered workpiece: the surface and the process as the robot loop made and placed them.
class RobotLayeredWorkpiece : public Workpiece {
 public:
  RobotLayeredWorkpiece(std::unique_ptr<milling::Surface> surface, std::unique_ptr<milling::MillingProcess> process)
      : surface_(std::move(surface)), process_(std::move(process)) {
    for (int k = 0; k < surface_->discs(); ++k) initial_area_.push_back(surface_->area(k));
  }
  void start(double t, const VectorXd& q, const VectorXd& qd) override { process_->start(t, q, qd); }
  void evaluate(double t, const VectorXd& q, const VectorXd& qd, VectorXd& u) override { process_->evaluate(t, q, qd, u); }
  bool input_jacobians(double t, const VectorXd& q, const VectorXd& qd, Eigen::MatrixXd& a, Eigen::MatrixXd& b) override {
    return process_->input_jacobians(t, q, qd, a, b);
  }
  void accept(double t, const VectorXd& q, const VectorXd& qd) override { process_->accept(t, q, qd); }
  const Vector3d& accepted_force() const override { return process_->accepted_force(); }
  const Vector3d& accepted_centre() const override { return process_->accepted_centre(); }
  double removed_volume() const override {
    double removed = 0;
    // in space a layer the tip only reached into counts by the mean fraction of it reached
    for (int k = 0; k < surface_->discs(); ++k)
      removed += (initial_area_[size_t(k)] - surface_->area(k)) * process_->tool().disc_thickness *
                 (process_->spatial() ? process_->mean_engagement(k) : 1.0);
    return removed;
  }
  long failed_updates() const override { return surface_->failed_erasures(); }
  double max_chip_thickness() const override { return process_->force_workspace().chip_thickness.maxCoeff(); }
  bool spatial() const override { return process_->spatial(); }
  void write_outputs(const std::string& dir) const override {
    milling::write_surface_csv(*surface_, (std::filesystem::path(dir) / "surface.csv").string());
  }

 private:
  std::unique_ptr<milling::Surface> surface_;
  std::unique_ptr<milling::MillingProcess> process_;
  std::vector<double> initial_area_;
};

class PlacedDexelWorkpiece : public DexelWorkpieceBase {
 public:
  PlacedDexelWorkpiece(const Model& model, const PlacedStock& s)
      : DexelWorkpieceBase(model, s.tool_frame, s.force_inputs, make_dexel_cutter(s.shape, s.tool, s.centre_cutting),
                           DexelStock({Eigen::Vector2d(0, 0), Eigen::Vector2d(s.size.x(), 0),
                                       Eigen::Vector2d(s.size.x(), -s.size.y()), Eigen::Vector2d(0, -s.size.y())},
                                      -s.size.z(), 0, s.resolution)),
        s_(s),
        shank_(make_end_mill(EndShape::flat, s.shape.radius, 0, s.size.norm() + s.shape.radius)),
        max_tilt_(max_untilted_angle(s)) {}
  void start(double t, const VectorXd& q, const VectorXd& qd) override {
    const ToolPose p0 = pose(t, q, qd);
    Vector3d where;
    if (material_in_tool(stock_, s_.shape, p0, nullptr, &where) ||
        material_in_tool(stock_, shank_, shank_pose(p0), nullptr, &where)) {
      char text[300];
      std::snprintf(text, sizeof text,
                    "the tool starts in the material (at x = %.4g mm, y = %.4g mm, z = %.4g mm of the workpiece): start "
                    "it above the top face or beside the workpiece",
                    where.x() * 1e3, where.y() * 1e3, where.z() * 1e3);
      throw UserError(text);
    }
    general_throughout_ = general_model_throughout(s_, s_.nominal_axis.isZero() ? p0.axis : s_.nominal_axis);
    set_accepted(t, p0, force(t, p0));
  }
  void accept(double t, const VectorXd& q, const VectorXd& qd) override {
    const ToolPose p = pose(t, q, qd);
    const Vector3d F = force(t, p);
    refuse_what_is_not_modelled(t, p);
    // A vertical flat end mill (the rim within a tenth of a z cell of the tip's plane) takes the
    // row-aligned sweeps, the same wedges as the helicoids' for that axis at a fraction of the cost
    // (the whole solid, end face included: a descent's floor too).
    if (s_.shape.shape == EndShape::flat && tilt(accepted_pose_) <= max_tilt_ && tilt(p) <= max_tilt_)
      remove_swept_by_teeth(stock_, cutter_, angle(accepted_t_), accepted_pose_.tip, angle(t), p.tip);
    else
      remove_swept_by_teeth(stock_, cutter_, angle(accepted_t_), accepted_pose_, angle(t), p);
    set_accepted(t, p, F);
  }
  bool spatial() const override { return true; }

 private:
  double angle(double t) const { return s_.spindle_angle0 + s_.spindle_speed * t; }
  static double tilt(const ToolPose& p) { return std::acos(std::clamp(p.axis.z(), -1.0, 1.0)); }
  // Whether the step at t takes the general edge model (its end teeth): see general_model_throughout.
  bool general_at(double t, const ToolPose& p) const {
    return general_throughout_ || tilt(p) > max_tilt_ || (s_.programmed_descent && s_.programmed_descent(t));
  }
  // The tip and the axis (tip to spindle) in the workpiece frame.
  ToolPose pose(double t, const VectorXd& q, const VectorXd& qd) override {
    compute_output_poses(model_, data_, t, q, qd);
    ToolPose p;
    p.tip = s_.rotation.transpose() * (data_.output_position.col(tool_frame_) - s_.origin);
    p.axis = -(s_.rotation.transpose() * (data_.output_rotation.block<3, 3>(0, 3 * tool_frame_) * s_.tool_axis)).normalized();
    return p;
  }
  ToolPose shank_pose(const ToolPose& p) const {
    ToolPose q = p;
    q.tip += s_.shape.flute_length * p.axis;
    return q;
  }
  // The force on the tool in ground axes: the general edge model (stock/dexel_cut.hpp) at the
  // robot's pose, the end teeth included, or the row-aligned flank cut with the axis taken as the
  // normal (no end-edge force).
  Vector3d force(double t, const ToolPose& p) override {
    general_ = general_at(t, p);
    if (general_) return s_.rotation * dexel_cutting_force(stock_, cutter_, s_.law, angle(t), p, chips_);
    return s_.rotation * dexel_cutting_force(stock_, cutter_, s_.law, angle(t), p.tip, chips_);
  }
  void refuse_what_is_not_modelled(double t, const ToolPose& p) {
    char text[500];
    Vector3d w;
    // the shank: only when its end reaches below the stock's top
    const Vector3d& a = p.axis;
    const double shank_low = p.tip.z() + s_.shape.flute_length * a.z() - s_.shape.radius * std::sqrt(std::max(0.0, 1 - a.z() * a.z()));
    if (shank_low < stock_.upper().z() && material_in_tool(stock_, shank_, shank_pose(p), nullptr, &w)) {
      std::snprintf(text, sizeof text,
                    "at t = %.9g s the tool's shank (above its flute length of %.4g mm) is in the material at x = %.4g mm, "
                    "y = %.4g mm, z = %.4g mm of the workpiece: the flutes do not reach that deep (check flute_length "
                    "and the program's depth)",
                    t, s_.shape.flute_length * 1e3, w.x() * 1e3, w.y() * 1e3, w.z() * 1e3);
      throw IntegrationFailure(text, t);
    }
    // (on the row-aligned cut the end edge stands clear: the tip's sag does not need the centre)
    if (general_ && !cutter_.centre_cutting && needs_centre_cutting(stock_, cutter_, p)) {
      std::snprintf(text, sizeof text,
                    "at t = %.9g s the tool (centre_cutting = false) would cut at its centre at x = %.4g mm, y = %.4g mm, "
                    "z = %.4g mm of the workpiece: its end teeth do not reach the axis (a plunge, a ramp or a helix "
                    "into the material needs a centre-cutting end mill)",
                    t, p.tip.x() * 1e3, p.tip.y() * 1e3, p.tip.z() * 1e3);
      throw IntegrationFailure(text, t);
    }
  }
  PlacedStock s_;
  EndMill shank_;  // the cylinder above the flutes, to the far side of the stock
  double max_tilt_ = 0;              // rad, max_untilted_angle
  bool general_throughout_ = false;  // general_model_throughout, set at start()
  bool general_ = false;             // the model of the last force
};
}  // namespace

bool material_in_tool(const DexelStock& stock, const EndMill& tool, const ToolPose& pose, const Vector3d* below_of,
                      Vector3d* where) {
  const Vector3d& a = pose.axis;
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(a[i]) > std::abs(a[k])) k = i;
  const DexelGrid& g = stock.grid(k);
  Vector3d lo, hi;
  bounding_box(tool, pose, lo, hi);
  const double tol = stock.tolerance();
  auto range = [&](int axis, int& i0, int& i1) {
    i0 = std::max(0, int(std::ceil((lo[axis] - stock.lower()[axis]) / stock.cell()[axis] - 0.5)));
    i1 = std::min(stock.cells(axis) - 1, int(std::floor((hi[axis] - stock.lower()[axis]) / stock.cell()[axis] - 0.5)));
  };
  int u0, u1, v0, v1;
  range(g.u, u0, u1);
  range(g.v, v0, v1);
  for (int iv = v0; iv <= v1; ++iv)
    for (int iu = u0; iu <= u1; ++iu) {
      const size_t idx = size_t(iu) + size_t(g.nu) * iv;
      if (g.top[idx] < lo[k] + tol || g.bottom[idx] > hi[k] - tol) continue;
      Vector3d o = Vector3d::Zero();
      o[g.u] = stock.centre(g.u, iu), o[g.v] = stock.centre(g.v, iv);
      double t0, t1;
      if (!line_interval(tool, pose, o, k, t0, t1)) continue;
      if (below_of) {  // the part of the line on the tip's side of the plane
        const double tp = (*below_of - o).dot(a) / a[k];
        if (a[k] > 0)
          t1 = std::min(t1, tp);
        else
          t0 = std::max(t0, tp);
      }
      for (const Segment& s : g.line[idx]) {
        const double x0 = std::max(s.lo, t0), x1 = std::min(s.hi, t1);
        if (x1 - x0 > tol) {
          if (where) *where = o, (*where)[k] = 0.5 * (x0 + x1);
          return true;
        }
      }
    }
  return false;
}

double max_untilted_angle(const PlacedStock& s) {
  const double cell_z = s.size.z() / std::max(1.0, std::ceil(s.size.z() / s.resolution - 1e-9));  // as DexelStock's
  return std::asin(std::min(1.0, 0.1 * cell_z / s.shape.radius));
}

bool general_model_throughout(const PlacedStock& s, const Vector3d& axis) {
  return s.shape.shape != EndShape::flat || std::acos(std::clamp(axis.normalized().z(), -1.0, 1.0)) > max_untilted_angle(s);
}

std::unique_ptr<Workpiece> make_layered_workpiece(std::unique_ptr<milling::Surface> surface,
                                                  std::unique_ptr<milling::MillingProcess> process) {
  return std::make_unique<RobotLayeredWorkpiece>(std::move(surface), std::move(process));
}

std::unique_ptr<Workpiece> make_placed_dexel_workpiece(const Model& model, const PlacedStock& s) {
  return std::make_unique<PlacedDexelWorkpiece>(model, s);
}

}  // namespace robomill::stock
