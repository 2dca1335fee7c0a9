#pragma once
// Coupling of the cutting process to any Model (seed Fig. 6): the tool centre is the model's tool
// output frame (plus the nominal path when the model only carries the deflection, as the modal
// tool does); the cutting force goes to three force inputs; the surface is updated after every
// accepted step with what the teeth swept since the previous one.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <initializer_list>

#include "core/model.hpp"
#include "integrators/inputs.hpp"
#include "milling/forces.hpp"
#include "milling/path.hpp"
#include "milling/surface.hpp"
#include "milling/tip_compliance.hpp"

namespace robomill::milling {

struct ProcessSettings {
  double surface_angle_step = M_PI / 180;  // rad, tooth tip arcs are split into chords this fine
  double surface_overlap = 0.2 * M_PI / 180;  // rad, consecutive erasers overlap by this
  double spindle_angle0 = 0;                  // rad at t = 0
  // Offer d(force)/d(q) to the integrator. Off by default: the force is only piecewise smooth
  // (teeth entering and leaving), the exact Jacobian makes Newton cycle across those kinks, and at
  // milling time steps the cutting stiffness is small next to M / (beta h^2), so the iteration
  // converges fast without it.
  bool provide_jacobian = false;
};

// Milling in space (a box workpiece with a pose): the tool centre goes into the workpiece frame
// (top face z = 0, material below), the cut is computed in the top face's plane, normal to the tool
// axis within `max_tilt`, and the force comes back to ground axes through the workpiece rotation
// (its z component, axial, is along the tool axis). The discs are layers of the workpiece, from the
// deepest (disc 0, at depth_limit) up to the top face; the tool tip's depth below the top face
// engages them, so a sagging robot cuts deeper. The surface is 2.5-D: a tilt beyond max_tilt, a tip
// deeper than depth_limit, or a tool moving down into material (plunging) stops the run. The
// tool's end may sit up to depth_tolerance inside a layer it has not cut (tip wander about a
// layer boundary); deeper in uncut material it plunges.
struct SpatialPlacement {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // workpiece axes in ground
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();        // workpiece origin in ground, m
  Eigen::Vector3d tool_axis = Eigen::Vector3d::UnitZ();    // tool frame axis, from spindle to tip
  double depth_limit = 0;       // m, the discs span [0, depth_limit] below the top face
  double max_tilt = 0;          // rad
  double plunge_tolerance = 0;  // m, descent over material allowed per accepted step
  double depth_tolerance = 0;   // m, how far the tool's end may reach into uncut material
};

// The largest tilt of the tool axis from the workpiece normal that the 2.5-D surface represents
// within `depth_tolerance` (rad): a flat end tilted by a has its rim R sin(a) lower on one side
// than its centre (the tip the layers are engaged by), and its flank at the top of the cut
// depth tan(a) sideways of the tip; both must stay within the tolerance the depth logic grants.
// Beyond it the floor and the walls need a 3-D stock.
inline double max_representable_tilt(double radius, double depth, double depth_tolerance) {
  return std::min(std::asin(std::min(1.0, depth_tolerance / radius)), std::atan(depth_tolerance / depth));
}

class MillingProcess : public InputProvider {
 public:
  // spindle_speed in rad/s. `path` is added to the output frame position (empty path: the frame is
  // the absolute tool position, as for a robot).
  MillingProcess(const Model& model, int tool_frame, std::array<int, 3> force_inputs,
                 const Tool& tool, const CuttingLaw& law, Surface& surface, double spindle_speed,
                 ToolPath path, ProcessSettings settings = {});
  // Milling in space (see SpatialPlacement); the tool's discs must span depth_limit.
  void place(const SpatialPlacement& placement);
  // A planar workpiece (no height): only the tool axis is checked, along +-z of the ground within
  // max_tilt, at every accepted step.
  void check_axis(const Eigen::Vector3d& tool_axis, double max_tilt);
  // A compliance in series at the tool point (tip_compliance.hpp): the tip, where the teeth cut,
  // is the frame's centre plus its deflection under the force; set before start().
  void set_tip_compliance(TipCompliance* compliance) { compliance_ = compliance; }

  // The state the surface was last updated at (call once before integrating).
  void start(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd);
  void evaluate(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                Eigen::VectorXd& u) override;
  bool input_jacobians(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                       Eigen::MatrixXd& du_dq, Eigen::MatrixXd& du_dqd) override;
  void accept(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) override;
  // d(inputs)/d(q), d(inputs)/d(qd) whatever provide_jacobian says.
  bool force_jacobian(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                      Eigen::MatrixXd& du_dq, Eigen::MatrixXd& du_dqd);

  // Tool centre in workpiece coordinates (spatial: its z is the tip's height above the top face),
  // of the frame (without a tip compliance's deflection; accepted_centre() has it).
  Eigen::Vector3d tool_centre(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd);
  // Spatial: angle between the tool axis and the workpiece's inward normal at the last
  // tool_centre() call, rad.
  double tilt() const { return tilt_; }
  bool spatial() const { return spatial_; }
  // Spatial: the mean engagement of disc k over the accepted steps it cut at (the fraction of the
  // layer's thickness the tip reached into), for the removed volume; 0 if it never cut.
  double mean_engagement(int k) const {
    return engaged_steps_[size_t(k)] > 0 ? engagement_sum_[size_t(k)] / engaged_steps_[size_t(k)] : 0.0;
  }
  double spindle_angle(double t) const { return settings_.spindle_angle0 + speed_ * t; }
  const Eigen::Vector3d& accepted_force() const { return accepted_force_; }
  const Eigen::Vector3d& accepted_centre() const { return accepted_centre_; }
  const ForceWorkspace& force_workspace() const { return ws_; }
  // Whether the tool's footprint (centre or rim) at `centre` meets the material of a disc.
  bool footprint_in_material(int disc, const Eigen::Vector2d& centre) const { return over_material(disc, centre); }
  const Tool& tool() const { return tool_; }

 private:
  const Model& model_;
  Data data_;
  int frame_;
  std::array<int, 3> inputs_;
  Tool tool_;
  CuttingLaw law_;
  Surface& surface_;
  double speed_;
  ToolPath path_;
  ProcessSettings settings_;
  ForceWorkspace ws_;
  EraseWorkspace erase_ws_;
  double accepted_t_ = 0;
  bool spatial_ = false, axis_checked_ = false;
  SpatialPlacement placement_;
  double tilt_ = 0;
  Eigen::Vector3d force_w_ = Eigen::Vector3d::Zero();
  std::vector<double> engagement_sum_, engaged_steps_;
  Eigen::Matrix3d dforce_ground_ = Eigen::Matrix3d::Zero();
  // Spatial: the engagement of each disc for the tip at depth d (m below the top face).
  void engage(double depth);
  bool over_material(int disc, const Eigen::Vector2d& centre) const;
  // Whether material of a disc lies under the end face away from its rim (plunging).
  bool end_in_material(int disc, const Eigen::Vector2d& centre) const;
  // Material of a disc at `centre` or on rings of these fractions of the radius.
  bool material_on_rings(int disc, const Eigen::Vector2d& centre, std::initializer_list<double> radii) const;
  // How far a tip may wander below a layer boundary before that layer counts (at most half a layer).
  double boundary_tolerance() const {
    return std::min(placement_.depth_tolerance, 0.5 * placement_.depth_limit / tool_.discs);
  }
  void check_spatial(double t, const Eigen::Vector3d& centre) const;
  Eigen::Vector3d force_at(double t, const Eigen::Vector3d& centre);  // ground axes
  // The force at the tip: `centre`, the frame's, becomes the tip's (with a tip compliance).
  Eigen::Vector3d force_at_tip(double t, Eigen::Vector3d& centre);
  TipCompliance* compliance_ = nullptr;
  Eigen::Vector3d accepted_centre_ = Eigen::Vector3d::Zero(), accepted_force_ = Eigen::Vector3d::Zero();
};

}  // namespace robomill::milling
