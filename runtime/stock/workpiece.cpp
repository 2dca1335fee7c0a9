#include "stock/workpiece.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/error.hpp"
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
    remove_swept_by_teeth(stock_, cutter_, angle(accepted_t_), accepted_centre_, angle(t), c);
    accepted_t_ = t;
    accepted_centre_ = c;
  }
  const Vector3d& accepted_force() const override { return accepted_force_; }
  const Vector3d& accepted_centre() const override { return accepted_centre_; }
  double removed_volume() const override { return stock_.removed_volume(); }
  long failed_updates() const override { return 0; }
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
  double angle0_ = 0, accepted_t_ = 0;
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

}  // namespace robomill::stock
