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

class DexelWorkpiece : public Workpiece {
 public:
  DexelWorkpiece(const Model& model, const PlanarCut& cut, double resolution, double angle0)
      : model_(model),
        data_(model),
        cut_(cut),
        // the flutes up to the top face: the solid over the cut's depth is all that cuts
        cutter_(make_dexel_cutter(make_end_mill(EndShape::flat, 0.5 * cut.tool.diameter, 0, cut.axial_depth), cut.tool)),
        stock_(cut.workpiece, -2 * cut.axial_depth, 0,
               Eigen::Vector3d(resolution, resolution, cut.axial_depth / std::ceil(cut.axial_depth / resolution - 1e-9))),
        angle0_(angle0) {
    if (cut.tool_frame < 0 || cut.tool_frame >= model.nout)
      throw UserError("model " + model.name + " has no output frame " + std::to_string(cut.tool_frame));
    for (int i : cut.force_inputs)
      if (i < 0 || i >= model.nu) throw UserError("model " + model.name + " has no input " + std::to_string(i));
    if (!(cut.spindle_speed > 0)) throw UserError("spindle speed must be positive");
  }
  void start(double t, const VectorXd& q, const VectorXd& qd) override {
    accepted_t_ = t;
    accepted_centre_ = tip(t, q, qd);
    // a tool starting in the material would cut its whole footprint at once: the flat end mill's
    // end teeth (plunging) are not modelled on the stock yet
    const Vector3d& c = accepted_centre_;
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
    accepted_force_ = dexel_cutting_force(stock_, cutter_, cut_.law, angle(t), accepted_centre_, chips_);
    accepted_chip_ = chips_.chip.size() > 0 ? chips_.chip.maxCoeff() : 0.0;
  }
  void evaluate(double t, const VectorXd& q, const VectorXd& qd, VectorXd& u) override {
    const Vector3d c = tip(t, q, qd);
    // the accepted state's force is the one it was integrated with (milling/process.cpp says why)
    const Vector3d F = t == accepted_t_ && c == accepted_centre_ ? accepted_force_
                                                                 : dexel_cutting_force(stock_, cutter_, cut_.law, angle(t), c, chips_);
    for (int i = 0; i < 3; ++i) u[cut_.force_inputs[size_t(i)]] = F[i];
  }
  void accept(double t, const VectorXd& q, const VectorXd& qd) override {
    const Vector3d c = tip(t, q, qd);
    accepted_force_ = dexel_cutting_force(stock_, cutter_, cut_.law, angle(t), c, chips_);
    accepted_chip_ = chips_.chip.size() > 0 ? chips_.chip.maxCoeff() : 0.0;
    remove_swept_by_teeth(stock_, cutter_, angle(accepted_t_), accepted_centre_, angle(t), c);
    accepted_t_ = t;
    accepted_centre_ = c;
  }
  const Vector3d& accepted_force() const override { return accepted_force_; }
  const Vector3d& accepted_centre() const override { return accepted_centre_; }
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
  Vector3d tip(double t, const VectorXd& q, const VectorXd& qd) {
    compute_output_poses(model_, data_, t, q, qd);
    Vector3d c = data_.output_position.col(cut_.tool_frame);
    c.head<2>() += cut_.path.position(t);
    c.z() = -cut_.axial_depth;  // planar: the tool's height is the cut's
    return c;
  }
  const Model& model_;
  Data data_;
  PlanarCut cut_;
  DexelCutter cutter_;
  DexelStock stock_;
  DexelChips chips_;
  double angle0_ = 0, accepted_t_ = 0, accepted_chip_ = 0;
  Vector3d accepted_centre_ = Vector3d::Zero(), accepted_force_ = Vector3d::Zero();
};
}  // namespace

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

// How far the end face may sit in material the program did not take it into before it counts as a
// plunge (m): the tip's wander about a floor the flank cut, a hundredth of a z cell (1 um at 0.1
// mm; the robot's tip in cases/robot6/pocket_al7075.toml sags 12 um in the R5 corner, 0.5 um a
// tooth period, so the end face sits that deep in the floor the teeth cut a tooth period before).
// A programmed ramp or helix into the material is
// refused whatever its slope (PlacedStock::programmed_descent): between the sweeps that clear the
// end face it goes down a tooth's share of its descent (1.6 um on the 1.8 deg helix of
// pocket_helix.nc), the end teeth's chip, which the cut on the stock does not model yet.
double end_face_tolerance(const DexelStock& stock) { return 1e-2 * stock.cell().z(); }

// Whether material lies on the tool's end face `height` above its tip plane, from 0.2 to 0.8 of
// the radius from its axis (the flank's chip reaches a feed per tooth in from the rim, never
// there; near the axis the teeth's sweeps, sectors about the moving tip, leave slivers a step's
// feed wide): the end face gone down into material. The lines of the grid closest to the axis, sampled at
// most 32 to a diameter (a plunge covers the end face; a single line does not tell it).
bool end_face_in_material(const DexelStock& stock, const EndMill& tool, const ToolPose& pose, double height,
                          Vector3d& where) {
  const Vector3d& a = pose.axis;
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(a[i]) > std::abs(a[k])) k = i;
  const DexelGrid& g = stock.grid(k);
  const double r = 0.8 * tool.radius, r_core = 0.2 * tool.radius;
  const Vector3d centre = pose.tip + height * a;
  const int u = g.u, v = g.v;
  auto range = [&](int axis, int& i0, int& i1) {  // the disc's extent across the lines, with the tilt
    const double half = r * std::sqrt(std::max(0.0, 1 - a[axis] * a[axis])) + 1e-12;
    i0 = std::max(0, int(std::ceil((centre[axis] - half - stock.lower()[axis]) / stock.cell()[axis] - 0.5)));
    i1 = std::min(stock.cells(axis) - 1, int(std::floor((centre[axis] + half - stock.lower()[axis]) / stock.cell()[axis] - 0.5)));
  };
  int u0, u1, v0, v1;
  range(u, u0, u1);
  range(v, v0, v1);
  const int stride = std::max(1, int(std::ceil(2 * r / stock.cell()[u] / 32)));
  for (int iv = v0; iv <= v1; iv += stride)
    for (int iu = u0; iu <= u1; iu += stride) {
      const size_t idx = size_t(iu) + size_t(g.nu) * iv;
      if (g.bottom[idx] > g.top[idx]) continue;
      Vector3d p;
      p[u] = stock.centre(u, iu), p[v] = stock.centre(v, iv), p[k] = 0;
      // where the line crosses the plane through `centre` normal to the axis
      p[k] = (centre - p).dot(a) / a[k];
      const double r2 = (p - centre).squaredNorm();
      if (r2 > r * r || r2 < r_core * r_core) continue;
      if (p[k] < g.bottom[idx] || p[k] > g.top[idx]) continue;
      for (const Segment& s : g.line[idx])
        if (s.lo < p[k] && p[k] < s.hi) {
          where = p;
          return true;
        }
    }
  return false;
}

class PlacedDexelWorkpiece : public Workpiece {
 public:
  PlacedDexelWorkpiece(const Model& model, const PlacedStock& s)
      : model_(model),
        data_(model),
        s_(s),
        cutter_(make_dexel_cutter(s.shape, s.tool)),
        stock_({Eigen::Vector2d(0, 0), Eigen::Vector2d(s.size.x(), 0), Eigen::Vector2d(s.size.x(), -s.size.y()),
                Eigen::Vector2d(0, -s.size.y())},
               -s.size.z(), 0, s.resolution),
        shank_(make_end_mill(EndShape::flat, s.shape.radius, 0, s.size.norm() + s.shape.radius)) {
    if (s.tool_frame < 0 || s.tool_frame >= model.nout)
      throw UserError("model " + model.name + " has no output frame " + std::to_string(s.tool_frame));
    for (int i : s.force_inputs)
      if (i < 0 || i >= model.nu) throw UserError("model " + model.name + " has no input " + std::to_string(i));
    max_tilt_ = max_untilted_angle(s);
  }
  void start(double t, const VectorXd& q, const VectorXd& qd) override {
    accepted_t_ = t;
    accepted_pose_ = pose(t, q, qd);
    Vector3d where;
    if (material_in_tool(stock_, s_.shape, accepted_pose_, nullptr, &where) ||
        material_in_tool(stock_, shank_, shank_pose(cut_pose(accepted_pose_)), nullptr, &where)) {
      char text[300];
      std::snprintf(text, sizeof text,
                    "the tool starts in the material (at x = %.4g mm, y = %.4g mm, z = %.4g mm of the workpiece): start "
                    "it above the top face or beside the workpiece",
                    where.x() * 1e3, where.y() * 1e3, where.z() * 1e3);
      throw UserError(text);
    }
    if (tilt(accepted_pose_) > max_tilt_) {
      char text[400];
      std::snprintf(text, sizeof text,
                    "the tool axis starts %.3g deg from the workpiece normal: the cut on the dexel stock models a tool "
                    "along the normal so far (within %.3g deg, a tenth of a cell at the rim; tilted teeth are not "
                    "modelled yet): check 'tool_axis' and the pose",
                    tilt(accepted_pose_) * 180 / M_PI, max_tilt_ * 180 / M_PI);
      throw UserError(text);
    }
    accepted_force_ = force_at(angle(t), accepted_pose_);
    accepted_chip_ = chips_.chip.size() > 0 ? chips_.chip.maxCoeff() : 0.0;
  }
  void evaluate(double t, const VectorXd& q, const VectorXd& qd, VectorXd& u) override {
    const ToolPose p = pose(t, q, qd);
    // the accepted state's force is the one it was integrated with (milling/process.cpp says why)
    const Vector3d F = t == accepted_t_ && p.tip == accepted_pose_.tip ? accepted_force_ : force_at(angle(t), p);
    for (int i = 0; i < 3; ++i) u[s_.force_inputs[size_t(i)]] = F[i];
  }
  void accept(double t, const VectorXd& q, const VectorXd& qd) override {
    const ToolPose p = pose(t, q, qd);
    accepted_force_ = force_at(angle(t), p);
    accepted_chip_ = chips_.chip.size() > 0 ? chips_.chip.maxCoeff() : 0.0;
    refuse_what_is_not_modelled(t, p);
    remove_swept_by_teeth(stock_, cutter_, angle(accepted_t_), cut_pose(accepted_pose_).tip, angle(t), cut_pose(p).tip);
    accepted_t_ = t;
    accepted_pose_ = p;
  }
  const Vector3d& accepted_force() const override { return accepted_force_; }
  const Vector3d& accepted_centre() const override { return accepted_pose_.tip; }
  double removed_volume() const override { return stock_.removed_volume(); }
  long failed_updates() const override { return 0; }
  double max_chip_thickness() const override { return accepted_chip_; }
  bool spatial() const override { return true; }
  void write_outputs(const std::string& dir) const override {
    write_stock_stl(stock_, (std::filesystem::path(dir) / "stock.stl").string());
    write_stock_height_csv(stock_, (std::filesystem::path(dir) / "stock_height.csv").string());
  }

 private:
  double angle(double t) const { return s_.spindle_angle0 + s_.spindle_speed * t; }
  static double tilt(const ToolPose& p) { return std::acos(std::clamp(p.axis.z(), -1.0, 1.0)); }
  // The tip and the axis (tip to spindle) in the workpiece frame.
  ToolPose pose(double t, const VectorXd& q, const VectorXd& qd) {
    compute_output_poses(model_, data_, t, q, qd);
    ToolPose p;
    p.tip = s_.rotation.transpose() * (data_.output_position.col(s_.tool_frame) - s_.origin);
    p.axis = -(s_.rotation.transpose() * (data_.output_rotation.block<3, 3>(0, 3 * s_.tool_frame) * s_.tool_axis)).normalized();
    return p;
  }
  ToolPose shank_pose(const ToolPose& p) const {
    ToolPose q = p;
    q.tip += s_.shape.flute_length * p.axis;
    return q;
  }
  // The pose the cut on the stock takes (stock/dexel_cut.hpp): the tip with its axis along the
  // normal (accept() refuses an axis beyond max_untilted_angle while cutting). The teeth's sweeps,
  // the force and the end face's and shank's checks all take this one, so that they agree.
  static ToolPose cut_pose(const ToolPose& p) {
    ToolPose c;
    c.tip = p.tip;
    return c;
  }
  // The force on the tool in ground axes.
  Vector3d force_at(double theta, const ToolPose& p) {
    return s_.rotation * dexel_cutting_force(stock_, cutter_, s_.law, theta, cut_pose(p).tip, chips_);
  }
  void refuse_what_is_not_modelled(double t, const ToolPose& pose) {
    char text[500];
    Vector3d w;
    const ToolPose p = cut_pose(pose);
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
    if (s_.programmed_descent) {
      const std::string move = s_.programmed_descent(t);
      if (!move.empty() && material_in_tool(stock_, s_.shape, p, nullptr, &w)) {
        std::snprintf(text, sizeof text,
                      "at t = %.9g s the tool goes down along its axis into the material (%s) at x = %.4g mm, y = %.4g "
                      "mm, z = %.4g mm of the workpiece: a ramp or a helix needs the end teeth's cut (bottom cutting), "
                      "which is not modelled on the dexel stock yet: enter the material from the side",
                      t, move.c_str(), w.x() * 1e3, w.y() * 1e3, w.z() * 1e3);
        throw IntegrationFailure(text, t);
      }
    }
    if (end_face_in_material(stock_, s_.shape, p, end_face_tolerance(stock_), w)) {
      std::snprintf(text, sizeof text,
                    "at t = %.9g s the tool plunges: its end face is more than %.3g um deep in material at x = %.4g mm, "
                    "y = %.4g mm, z = %.4g mm of the workpiece (tip at z = %.4g mm), and the end teeth's cut (bottom "
                    "cutting) is not modelled on the dexel stock yet: enter the material from the side (or the tip "
                    "sags that far: a stiffer robot or controller)",
                    t, end_face_tolerance(stock_) * 1e6, w.x() * 1e3, w.y() * 1e3, w.z() * 1e3, p.tip.z() * 1e3);
      throw IntegrationFailure(text, t);
    }
    if (tilt(pose) > max_tilt_ && (accepted_chip_ > 0 || material_in_tool(stock_, s_.shape, pose, nullptr, &w))) {
      std::snprintf(text, sizeof text,
                    "at t = %.9g s the tool cuts with its axis %.3g deg from the workpiece normal at x = %.4g mm, y = "
                    "%.4g mm: the cut on the dexel stock models a tool along the normal so far (within %.3g deg; "
                    "tilted teeth are not modelled yet)",
                    t, tilt(pose) * 180 / M_PI, p.tip.x() * 1e3, p.tip.y() * 1e3, max_tilt_ * 180 / M_PI);
      throw IntegrationFailure(text, t);
    }
  }
  const Model& model_;
  Data data_;
  PlacedStock s_;
  DexelCutter cutter_;
  DexelStock stock_;
  EndMill shank_;  // the cylinder above the flutes, to the far side of the stock
  DexelChips chips_;
  double max_tilt_ = 0, accepted_t_ = 0, accepted_chip_ = 0;
  ToolPose accepted_pose_;
  Vector3d accepted_force_ = Vector3d::Zero();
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

std::unique_ptr<Workpiece> make_layered_workpiece(std::unique_ptr<milling::Surface> surface,
                                                  std::unique_ptr<milling::MillingProcess> process) {
  return std::make_unique<RobotLayeredWorkpiece>(std::move(surface), std::move(process));
}

std::unique_ptr<Workpiece> make_placed_dexel_workpiece(const Model& model, const PlacedStock& s) {
  return std::make_unique<PlacedDexelWorkpiece>(model, s);
}

}  // namespace robomill::stock
