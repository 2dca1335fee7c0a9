#pragma once
// Linearization of M(q) qdd = f(q, qd, t, u) about a configuration q0 at rest (qd = 0, qdd = 0):
//   M δqdd + C δqd + K δq = 0,   M = M(q0),  C = −∂f/∂qd,  K = ∂(M qdd)/∂q − ∂f/∂q  (qdd = 0).
// Coordinates in the clamp set are held fixed: their rows and columns are removed.
// If q0 is not a static equilibrium, f(q0) ≠ 0 on the retained coordinates: it is reported as
// `residual` (the force that would have to hold the configuration), and the linear model is the
// one of the system held there by that constant force.
#include <Eigen/Dense>

#include <string>
#include <vector>

#include "core/model.hpp"

namespace robomill {

struct LinearSystem {
  // Sizes everything for `model` with the named coordinates clamped (UserError for an unknown
  // or repeated name, or if nothing is left).
  LinearSystem(const Model& model, const std::vector<std::string>& clamp);

  std::vector<int> retained;  // model coordinate index of each row/column
  std::vector<int> clamped;   // model coordinate indices held fixed
  Eigen::MatrixXd M, C, K;    // retained x retained
  Eigen::VectorXd residual;   // f(q0, 0, t, u) on the retained coordinates
  Eigen::VectorXd q;          // the configuration linearized about (all coordinates)
  double t = 0;
  Eigen::VectorXd zero;       // nq zeros: the rates and accelerations of the state

  int size() const { return static_cast<int>(retained.size()); }
};

// Fills lin.M, lin.C, lin.K, lin.residual at (t, q, qd = 0, qdd = 0, u). Uses data as workspace;
// does not allocate.
void linearize(const Model& model, Data& data, LinearSystem& lin, const Eigen::VectorXd& q,
               const Eigen::VectorXd& u, double t = 0.0);

// A configuration that is not a static equilibrium is linearized as if held by its residual force:
// the warning that says so, naming the coordinate with the largest residual (none when the
// residual is within 1e-9 of the stiffness scale).
std::vector<std::string> equilibrium_warnings(const Model& model, const LinearSystem& lin);

// The translational x and y rows of output frame `frame`'s Jacobian at (lin.t, lin.q, qd = 0), restricted
// to the retained coordinates: a force F at the frame point does generalized work J^T F.
// jxy must be 2 x lin.size().
void frame_jacobian_xy(const Model& model, Data& data, const LinearSystem& lin, int frame,
                       Eigen::Ref<Eigen::MatrixXd> jxy);
// The same with the z row too when `j` has 3 rows (x, y, z); 2 rows: x, y.
void frame_jacobian_translation(const Model& model, Data& data, const LinearSystem& lin, int frame,
                                Eigen::Ref<Eigen::MatrixXd> j);

}  // namespace robomill
