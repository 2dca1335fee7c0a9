#pragma once
// The static equilibrium a run starts from (`[initial] equilibrium = true`): the coordinates the
// controller sets (its joints) keep their given values, the actuators take the inputs that hold
// them there, and every other coordinate (a joint-compliant arm's motor angles behind their
// springs, a flexible link's deflections) settles where gravity, the springs and the held inputs
// balance: f(q, 0, t, u) = 0, the generated f at zero rate and acceleration. Newton on the
// unknowns x = (u_actuators, q_others) with the Jacobian [df/du, -K] of the linearization
// (linear/linearize.hpp: K = -df/dq at rest), each step halved until |f| decreases, so a pose far
// from rest (a beam's first sag) converges too. Without a controller nothing is held and all
// coordinates are solved under the given inputs. Runs once before the run: it may allocate.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/model.hpp"

namespace robomill::control {

struct Equilibrium {
  Eigen::VectorXd q;    // nq: the static pose (held coordinates unchanged)
  Eigen::VectorXd u;    // nu: the given inputs with the actuators' holding values
  double residual = 0;  // max |f| at the solution (N or N m)
  int iterations = 0;
};

// `held` coordinates keep q0's values; `actuators` (one per held coordinate, may be empty when
// nothing is held) are solved; the other inputs stay at u0. Throws UserError when the statics are
// singular (a coordinate with no stiffness and no actuator: the message names it) or Newton does
// not converge in 50 iterations.
Equilibrium solve_equilibrium(const Model& model, const Eigen::VectorXd& q0, const Eigen::VectorXd& u0,
                              const std::vector<int>& held, const std::vector<int>& actuators, double t = 0);

}  // namespace robomill::control
