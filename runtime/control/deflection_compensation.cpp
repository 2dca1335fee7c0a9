#include "control/deflection_compensation.hpp"

#include "core/error.hpp"

namespace robomill::control {

namespace {
std::vector<std::string> names_of(const Model& model, const std::vector<int>& held) {
  std::vector<std::string> names;
  for (int i : held) names.push_back(model.coordinate_names[i]);
  if (int(names.size()) >= model.nq)
    throw UserError("deflection_compensation: model " + model.name +
                    " has no compliance behind the controller's feedback coordinates (a rigid model: the servo holds its "
                    "tool rigidly; nothing to compensate)");
  return names;
}
}  // namespace

DeflectionCompensation::DeflectionCompensation(const Model& model, int frame, const std::vector<int>& held,
                                               const Eigen::VectorXd& rest)
    : model_(model), data_(model), frame_(frame), lin_(model, names_of(model, held)) {
  const int n = lin_.size();
  J_.resize(3, n);
  KinvJt_.resize(n, 3);
  u_ = Eigen::VectorXd::Zero(model.nu);
  lu_ = Eigen::PartialPivLU<Eigen::MatrixXd>(n);
  Eigen::Vector3d d;
  if (!deflection(0, rest, Eigen::Vector3d::Zero(), d))
    throw UserError("deflection_compensation: the stiffness behind the feedback coordinates of model " + model.name +
                    " is singular at the initial pose (a coordinate nothing holds)");
}

bool DeflectionCompensation::deflection(double t, const Eigen::VectorXd& q, const Eigen::Vector3d& force,
                                        Eigen::Vector3d& out) {
  linearize(model_, data_, lin_, q, u_, t);
  frame_jacobian_translation(model_, data_, lin_, frame_, J_);
  lu_.compute(lin_.K);
  const auto pivots = lu_.matrixLU().diagonal().cwiseAbs();
  if (!(pivots.minCoeff() > 1e-12 * pivots.maxCoeff())) return false;
  KinvJt_.noalias() = lu_.solve(J_.transpose());
  compliance_.noalias() = J_ * KinvJt_;
  out.noalias() = compliance_ * force;
  return out.allFinite();
}

}  // namespace robomill::control
