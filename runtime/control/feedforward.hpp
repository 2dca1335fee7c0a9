#pragma once
// Input feedforward of the joint controller (`[controller] feedforward`): the actuator inputs that
// make the model itself follow the joint set point's motion, added to the PID outputs so that the
// PIDs only correct what the model does not predict.
//
// The set point moves the controller's joints with rates qd_j and accelerations qdd_j; each
// feedback coordinate (a joint-compliant arm's motor angle) moves with its joint, and the other
// coordinates (link deflections) are held: the model's motion is qd = P qd_j, qdd = P qdd_j with
// P (nq x n) ones at (joint i, i) and (feedback i, i). The inputs u solve the equations of motion
// projected on that motion (virtual work: a joint spring's torque on its link and on its motor
// cancel),  P^T f(q, qd, u) = P^T M(q) qdd,  through the actuators' law (for a geared DC motor,
// f = N Km (U - Kb N qd)/Ra, seed Eqs. 7-8):
//   velocity:          P^T (df/du) u = -P^T (df/dqd) qd          (back-EMF, viscous damping)
//   acceleration:      P^T (df/du) u = P^T (M qdd - (df/dqd) qd)  (and the inertia, rotors included)
//   inverse_dynamics:  P^T f(q, qd, u) = P^T M qdd in full       (and Coriolis, centrifugal, gravity)
// The first two are added to the gravity compensation; the inverse dynamics holds gravity itself,
// so it replaces the compensation's inputs (the compensation still gives the feedback coordinates'
// static set points). Nothing allocates in compute().
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/model.hpp"

namespace robomill::control {

enum class FeedforwardKind { none, velocity, acceleration, inverse_dynamics };

// "none", "velocity", "acceleration", "inverse_dynamics"; false for anything else.
bool parse_feedforward(const std::string& text, FeedforwardKind& kind);

class InputFeedforward {
 public:
  // Throws UserError when P^T df/du is singular at the rest pose (an actuator that moves no joint).
  InputFeedforward(const Model& model, FeedforwardKind kind, const std::vector<int>& joints,
                   const std::vector<int>& feedback, const std::vector<int>& actuators, const Eigen::VectorXd& rest);
  // q: the model's reference pose (nq); qd_j, qdd_j: the joints' set-point rates and accelerations
  // (n). inputs (n, one per actuator) out. Returns false when P^T df/du is singular there.
  bool compute(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd_j, const Eigen::VectorXd& qdd_j,
               Eigen::VectorXd& inputs);
  FeedforwardKind kind() const { return kind_; }
  bool includes_gravity() const { return kind_ == FeedforwardKind::inverse_dynamics; }

 private:
  const Model& model_;
  Data data_;
  FeedforwardKind kind_;
  std::vector<int> actuators_;
  Eigen::MatrixXd P_, B_;  // nq x n; n x n = P^T df/du
  Eigen::VectorXd qd_, qdd_, zero_, u_, rhs_, du_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
};

}  // namespace robomill::control
