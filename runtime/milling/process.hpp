#pragma once
// Coupling of the cutting process to any Model (seed Fig. 6): the tool centre is the model's tool
// output frame (plus the nominal path when the model only carries the deflection, as the modal
// tool does); the cutting force goes to three force inputs; the surface is updated after every
// accepted step with what the teeth swept since the previous one.
#include <array>
#include <functional>

#include "core/model.hpp"
#include "integrators/inputs.hpp"
#include "milling/forces.hpp"
#include "milling/path.hpp"
#include "milling/surface.hpp"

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

class MillingProcess : public InputProvider {
 public:
  // spindle_speed in rad/s. `path` is added to the output frame position (empty path: the frame is
  // the absolute tool position, as for a robot).
  MillingProcess(const Model& model, int tool_frame, std::array<int, 3> force_inputs,
                 const Tool& tool, const CuttingLaw& law, Surface& surface, double spindle_speed,
                 ToolPath path, ProcessSettings settings = {});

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

  Eigen::Vector3d tool_centre(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd);
  double spindle_angle(double t) const { return settings_.spindle_angle0 + speed_ * t; }
  const Eigen::Vector3d& accepted_force() const { return accepted_force_; }
  const Eigen::Vector3d& accepted_centre() const { return accepted_centre_; }
  const ForceWorkspace& force_workspace() const { return ws_; }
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
  Eigen::Vector3d accepted_centre_ = Eigen::Vector3d::Zero(), accepted_force_ = Eigen::Vector3d::Zero();
};

}  // namespace robomill::milling
