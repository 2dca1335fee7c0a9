#pragma once
// The workpiece model a run loop mills, behind one interface: the run chooses it once (the
// layered 2.5-D surface of milling/process.hpp, the seed's method and the default, or the dexel
// stock of stock/dexel_cut.hpp) and otherwise only talks to it through this. Like
// milling::MillingProcess, it is an InputProvider: the cutting force goes to three inputs of a
// Model, the tool centre comes from one of its output frames (plus a nominal path), and the
// workpiece is cut once per accepted step (accept), the state it was last cut at set by start().
#include <Eigen/Dense>
#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/model.hpp"
#include "integrators/inputs.hpp"
#include "milling/forces.hpp"
#include "milling/path.hpp"
#include "milling/process.hpp"
#include "stock/dexel_cut.hpp"

namespace robomill::stock {

class Workpiece : public InputProvider {
 public:
  // Call once before integrating.
  virtual void start(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) = 0;
  virtual const Eigen::Vector3d& accepted_force() const = 0;   // N, ground axes
  virtual const Eigen::Vector3d& accepted_centre() const = 0;  // m, the tool centre (tip for the stock)
  virtual double removed_volume() const = 0;                   // m^3
  virtual long failed_updates() const = 0;                     // layered: failed erasures
  virtual double max_chip_thickness() const = 0;  // m, the accepted step's largest chip (0: not cutting)
  // Whether accepted_centre() is in a placed box's frame, its z the tip's height above the top
  // face (else the centre in the plane).
  virtual bool spatial() const = 0;
  // The machined workpiece into a run directory: surface.csv (layered) or stock.stl and
  // stock_height.csv (dexel).
  virtual void write_outputs(const std::string& dir) const = 0;
};

// What the dexel workpieces share (the planar row-aligned one, the shaped one of
// stock/shaped_workpiece.hpp, the robot's placed one): the stock, the cutter, the accepted state
// and its force, the outputs. A subclass gives the pose of the tool at a state and the force there
// (pose, force); evaluate() returns the accepted state's force at that state (the one it was
// integrated with, milling/process.cpp says why) and the force at any other; start() and accept()
// stay the subclass's (what it refuses, how it sweeps), through set_accepted().
class DexelWorkpieceBase : public Workpiece {
 public:
  void evaluate(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::VectorXd& u) override;
  const Eigen::Vector3d& accepted_force() const override { return accepted_force_; }
  const Eigen::Vector3d& accepted_centre() const override { return accepted_pose_.tip; }
  double removed_volume() const override { return stock_.removed_volume(); }
  long failed_updates() const override { return 0; }
  double max_chip_thickness() const override { return accepted_chip_; }
  // stock.stl and stock_height.csv
  void write_outputs(const std::string& dir) const override;

 protected:
  // Throws UserError for a frame or an input the model does not have.
  DexelWorkpieceBase(const Model& model, int tool_frame, const std::array<int, 3>& force_inputs, DexelCutter cutter,
                     DexelStock stock);
  virtual ToolPose pose(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) = 0;
  virtual Eigen::Vector3d force(double t, const ToolPose& p) = 0;  // N on the tool, the inputs' axes; fills chips_
  // The state the stock was last cut at, its force and its largest chip (chips_, as force() left it).
  void set_accepted(double t, const ToolPose& p, const Eigen::Vector3d& F);
  const Model& model_;
  Data data_;
  int tool_frame_ = 0;
  std::array<int, 3> force_inputs_{0, 1, 2};
  DexelCutter cutter_;
  DexelStock stock_;
  DexelChips chips_;
  double accepted_t_ = 0, accepted_chip_ = 0;
  ToolPose accepted_pose_;
  Eigen::Vector3d accepted_force_ = Eigen::Vector3d::Zero();
};

// A planar cut (the modal tool of `robomill mill`): the tool's axis is the workpiece normal, its
// tip axial_depth below the top face; the workpiece is the polygon.
struct PlanarCut {
  std::array<int, 3> force_inputs{0, 1, 2};
  int tool_frame = 0;
  milling::ToolGeometry tool;
  milling::CuttingLaw law;
  double spindle_speed = 0;  // rad/s
  milling::ToolPath path;
  std::vector<Eigen::Vector2d> workpiece;
  double axial_depth = 0, max_disc_thickness = 0;  // m
};

// The layered surface: the seed's eraser of matter (milling/surface.hpp), `regions` erased first.
std::unique_ptr<Workpiece> make_layered_workpiece(const Model& model, const PlanarCut& cut, double cell_size,
                                                  const milling::ProcessSettings& settings,
                                                  const std::vector<std::vector<Eigen::Vector2d>>& regions);

// A robot's layered workpiece: the surface and the process on it (which refers to it) as the robot
// loop made and placed them. Its removed volume is summed by layer, in space each layer weighted
// by the mean fraction of it the tip reached into (MillingProcess::mean_engagement).
std::unique_ptr<Workpiece> make_layered_workpiece(std::unique_ptr<milling::Surface> surface,
                                                  std::unique_ptr<milling::MillingProcess> process);

// A robot's dexel stock: a box [0, lx] x [-ly, 0] x [-lz, 0] in the workpiece frame (top face z =
// 0), placed in ground by `rotation` and `origin`; the tool's tip is the output frame's origin and
// its axis the frame's `tool_axis` (spindle to tip), so a tilted tool is whatever the robot holds.
struct PlacedStock {
  std::array<int, 3> force_inputs{0, 1, 2};
  int tool_frame = 0;
  EndMill shape;
  milling::ToolGeometry tool;
  milling::CuttingLaw law;
  double spindle_speed = 0;  // rad/s
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // lx, ly, lz, m
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // workpiece axes in ground
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();        // workpiece origin in ground, m
  Eigen::Vector3d tool_axis = Eigen::Vector3d::UnitZ();    // tool frame axis, spindle to tip
  double resolution = 0;        // m
  bool centre_cutting = true;   // whether the end teeth reach the axis (stock/dexel_cut.hpp)
  double spindle_angle0 = 0;    // rad at t = 0
  // Whether the programmed motion goes down along the tool axis at time t (a G1 with Z going down,
  // a G2/G3 helix, a descending [trajectory] velocity): the end teeth cut the axial feed per tooth
  // there. Empty function: no programmed motion (never).
  std::function<bool(double t)> programmed_descent;
  // The programmed tool axis (tip to spindle, workpiece frame); zero: the axis at the start.
  Eigen::Vector3d nominal_axis = Eigen::Vector3d::Zero();
};

// The largest angle between the tool axis and the workpiece normal at which a flat end mill's cut
// takes the axis as the normal (the row-aligned flank cut): its rim then lies within a tenth of a z
// cell of the tip's plane (rad; 0.115 deg for a 10 mm tool at 0.1 mm).
double max_untilted_angle(const PlacedStock& s);

// Which cut the stock takes (docs/stock.md, "Robot runs"): a vertical flat end mill (the nominal
// axis within max_untilted_angle) moving without a programmed descent takes the row-aligned flank
// cut (no end-edge force: real flat end mills are dished, the end edge stands clear of the floor the
// corner cut); a programmed descent, a tilted axis, a ball or a bull nose take the general edge
// model with its end teeth.
bool general_model_throughout(const PlacedStock& s, const Eigen::Vector3d& axis);

// The cut at every step is the one general_model_throughout and programmed_descent choose (a step
// whose actual axis wanders past max_untilted_angle takes the general model too). Throws UserError for what it does not model (make_dexel_cutter:
// runout); start() throws UserError for a tool that starts in the material. At run time
// (IntegrationFailure, exit 3, rows kept) it stops, saying what and where, when the tool's shank
// (above flute_length) meets the material and when a tool without centre cutting would have to
// cut at its centre on the general model (a plunge, a ramp, a helix).
std::unique_ptr<Workpiece> make_placed_dexel_workpiece(const Model& model, const PlacedStock& s);

// Material of the stock inside the tool's solid at `pose`, beyond the plane through
// `below_of` normal to the axis on the tip's side (nullptr: anywhere in the solid); its first
// point found in `where` (m). Lines along the grid closest to the tool axis.
bool material_in_tool(const DexelStock& stock, const EndMill& tool, const ToolPose& pose,
                      const Eigen::Vector3d* below_of, Eigen::Vector3d* where = nullptr);

// The dexel stock of `resolution` (m; the z cells end at the tip's depth), a flat end mill
// (stock/dexel_cut.hpp); the stock spans twice the depth below the top face.
std::unique_ptr<Workpiece> make_dexel_workpiece(const Model& model, const PlanarCut& cut, double resolution,
                                                double spindle_angle0 = 0);

}  // namespace robomill::stock
