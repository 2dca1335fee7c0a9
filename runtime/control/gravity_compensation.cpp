#include "control/gravity_compensation.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace robomill::control {

GravityCompensation::GravityCompensation(const Model& model, std::vector<int> joints,
                                         std::vector<int> actuators, const Eigen::VectorXd& rest)
    : model_(model), data_(model), joints_(std::move(joints)), actuators_(std::move(actuators)) {
  if (joints_.size() != actuators_.size())
    throw UserError("gravity compensation needs as many actuators as joints");
  for (int i = 0; i < model.nq; ++i)
    if (std::find(joints_.begin(), joints_.end(), i) == joints_.end()) others_.push_back(i);
  q_ = rest;
  qd_ = qdd_ = Eigen::VectorXd::Zero(model.nq);
  u_ = Eigen::VectorXd::Zero(model.nu);
  x_ = dx_ = Eigen::VectorXd::Zero(model.nq);
  jx_.resize(model.nq, model.nq);
  lu_ = Eigen::PartialPivLU<Eigen::MatrixXd>(model.nq);
  Eigen::VectorXd qj(joints_.size()), held(joints_.size());
  for (size_t i = 0; i < joints_.size(); ++i) qj[i] = rest[joints_[i]];
  if (!solve(0, qj, held))
    throw UserError("gravity compensation: the actuators cannot hold the model " + model.name +
                    " at its initial pose (df/du does not reach every joint, or a coordinate is free)");
}

bool GravityCompensation::solve(double t, const Eigen::VectorXd& qj, Eigen::VectorXd& inputs,
                                const Eigen::VectorXd* load) {
  const int na = int(actuators_.size());
  for (int i = 0; i < na; ++i) q_[joints_[i]] = qj[i];
  // an external load sets its own scale (a planar robot's gravity asks nothing of its joints)
  const double load_tolerance = load ? 1e-12 * load->cwiseAbs().maxCoeff() : 0.0;
  for (int iteration = 0; iteration < 20; ++iteration) {
    compute_dynamics(model_, data_, t, q_, qd_, u_);
    if (load) data_.forces += *load;
    residual_ = data_.forces.cwiseAbs().maxCoeff();
    if (tolerance_ < 0) tolerance_ = 1e-12 * residual_;  // the first call: the unheld load sets the scale
    if (residual_ <= std::max({tolerance_, load_tolerance, 1e-30})) {  // 1e-30 N: nothing to hold
      for (int i = 0; i < na; ++i) inputs[i] = u_[actuators_[i]];
      return true;
    }
    compute_jacobians(model_, data_, t, q_, qd_, qdd_, u_);
    for (int i = 0; i < na; ++i) jx_.col(i) = data_.dforces_du.col(actuators_[i]);
    for (size_t k = 0; k < others_.size(); ++k) jx_.col(na + k) = data_.dforces_dq.col(others_[k]);
    lu_.compute(jx_);
    const auto pivots = lu_.matrixLU().diagonal().cwiseAbs();  // singular: no holding inputs
    if (!(pivots.minCoeff() > 1e-14 * pivots.maxCoeff())) return false;
    dx_ = lu_.solve(data_.forces);
    if (!dx_.allFinite()) return false;
    for (int i = 0; i < na; ++i) u_[actuators_[i]] -= dx_[i];
    for (size_t k = 0; k < others_.size(); ++k) q_[others_[k]] -= dx_[na + k];
  }
  return false;
}

}  // namespace robomill::control
