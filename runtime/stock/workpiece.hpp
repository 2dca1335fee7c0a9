#pragma once
// The workpiece model a run loop mills, behind one interface: the run chooses it once (the
// layered 2.5-D surface of milling/process.hpp, the seed's method and the default, or the dexel
// stock of stock/dexel_cut.hpp) and otherwise only talks to it through this. Like
// milling::MillingProcess, it is an InputProvider: the cutting force goes to three inputs of a
// Model, the tool centre comes from one of its output frames (plus a nominal path), and the
// workpiece is cut once per accepted step (accept), the state it was last cut at set by start().
#include <Eigen/Dense>
#include <array>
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
  // The machined workpiece into a run directory: surface.csv (layered) or stock.stl and
  // stock_height.csv (dexel).
  virtual void write_outputs(const std::string& dir) const = 0;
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

// The dexel stock of `resolution` (m; the z cells end at the tip's depth), a flat end mill
// (stock/dexel_cut.hpp); the stock spans twice the depth below the top face.
std::unique_ptr<Workpiece> make_dexel_workpiece(const Model& model, const PlanarCut& cut, double resolution,
                                                double spindle_angle0 = 0);

}  // namespace robomill::stock
