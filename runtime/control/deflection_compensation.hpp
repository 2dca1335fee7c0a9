#pragma once
// Deflection compensation (`[controller] deflection_compensation`): the tool's set point shifted
// against the static deflection the measured cutting force causes, so that the deflected tool is
// where the program wants it. The deflection is the model's own: with the controller's feedback
// coordinates held (its integrators hold the motor angles at their set points whatever the load),
// the other coordinates (link angles behind joint springs, link deflections) give way to a tool
// force F by K_rr^-1 J_r^T F, K_rr the linearized stiffness (linear/linearize.hpp, gravity's
// geometric stiffness included) and J_r the tool frame's translational Jacobian over them; the tool
// moves by C F with the tool-point compliance C = J_r K_rr^-1 J_r^T (3 x 3, m/N), evaluated at the
// set point's static pose at every sample (the compliance changes along the path). A rigid model
// (nothing behind the feedback coordinates) has nothing to compensate and is refused. Nothing
// allocates in deflection().
#include <Eigen/Dense>
#include <vector>

#include "core/model.hpp"
#include "linear/linearize.hpp"

namespace robomill::control {

class DeflectionCompensation {
 public:
  // `held`: the coordinates the servo holds (the feedback coordinates). Throws UserError when
  // nothing is left to deflect or the stiffness behind them is singular at `rest`.
  DeflectionCompensation(const Model& model, int frame, const std::vector<int>& held, const Eigen::VectorXd& rest);
  // The tool's static deflection under `force` (ground axes, N) at pose q (nq); false when the
  // stiffness is singular there.
  bool deflection(double t, const Eigen::VectorXd& q, const Eigen::Vector3d& force, Eigen::Vector3d& out);
  const Eigen::Matrix3d& compliance() const { return compliance_; }  // m/N, at the last call

 private:
  const Model& model_;
  Data data_;
  int frame_;
  LinearSystem lin_;
  Eigen::MatrixXd J_, KinvJt_;
  Eigen::VectorXd u_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  Eigen::Matrix3d compliance_ = Eigen::Matrix3d::Zero();
};

}  // namespace robomill::control
