#pragma once
// Gravity compensation for any model: the actuator inputs that hold the robot still with its
// joints at a set point. With the joints q_j fixed, Newton solves f(q, 0, u) = 0 (the generated
// f at zero rate and acceleration: gravity, springs, actuator laws at zero speed) for the
// actuator inputs u_a and the model's other coordinates q_o (motor angles behind a joint spring,
// link deflections), with the generated df/du and df/dq. For a DC motor, f = N Km (U - Kb N qd)/Ra
// at zero speed gives U = Ra tau / (N Km) for the torque tau that gravity asks of its joint. The
// other inputs (cutting forces) are held at zero: only the robot's own load is compensated.
// Nothing allocates in solve().
#include <Eigen/Dense>
#include <vector>

#include "core/model.hpp"

namespace robomill::control {

class GravityCompensation {
 public:
  // Throws UserError when the actuators cannot hold the joints (as many actuators as joints are
  // needed, and df/du must reach every joint's equation) at the model's initial pose.
  GravityCompensation(const Model& model, std::vector<int> joints, std::vector<int> actuators,
                      const Eigen::VectorXd& rest);
  // Joint values qj in; the holding inputs (one per actuator) and the full static pose out.
  // `load` (nq generalized forces, optional) is an external load held too: f(q, 0, u) + load = 0
  // (the force compensation's Jᵀ F). Returns false when Newton does not converge.
  bool solve(double t, const Eigen::VectorXd& qj, Eigen::VectorXd& inputs, const Eigen::VectorXd* load = nullptr);
  const Eigen::VectorXd& static_pose() const { return q_; }  // nq, after solve()
  double residual() const { return residual_; }

 private:
  const Model& model_;
  Data data_;
  std::vector<int> joints_, actuators_, others_;
  Eigen::VectorXd q_, qd_, qdd_, u_, x_, dx_;
  Eigen::MatrixXd jx_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  double residual_ = 0, tolerance_ = -1;  // N (m), on max |f|
};

}  // namespace robomill::control
