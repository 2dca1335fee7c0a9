#include "control/equilibrium.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "linear/linearize.hpp"

namespace robomill::control {

Equilibrium solve_equilibrium(const Model& model, const Eigen::VectorXd& q0, const Eigen::VectorXd& u0,
                              const std::vector<int>& held, const std::vector<int>& actuators, double t) {
  if (held.size() != actuators.size())
    throw UserError("equilibrium: as many actuators as held coordinates are needed");
  if (q0.size() != model.nq || u0.size() != model.nu) throw UserError("equilibrium: the state has the wrong size");
  std::vector<int> others;
  for (int i = 0; i < model.nq; ++i)
    if (std::find(held.begin(), held.end(), i) == held.end()) others.push_back(i);
  const int na = int(actuators.size()), n = model.nq;  // unknowns: na inputs and nq - na coordinates
  Data data(model);
  LinearSystem lin(model, {});  // nothing clamped: every equation, K = -df/dq at rest
  Equilibrium e{q0, u0, 0, 0};
  auto residual_at = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& u) {
    linearize(model, data, lin, q, u, t);
    return lin.residual.cwiseAbs().maxCoeff();
  };
  double r = residual_at(e.q, e.u);
  // the unheld load sets the scale (a planar arm's gravity asks nothing: 1 N floor)
  const double tolerance = 1e-11 * std::max(r, 1.0);
  Eigen::MatrixXd J(n, n);
  Eigen::VectorXd dx(n), q_try(n), u_try(e.u.size());
  for (e.iterations = 0; e.iterations < 50; ++e.iterations) {
    e.residual = r;
    if (r <= tolerance) return e;
    for (int i = 0; i < na; ++i) J.col(i) = data.dforces_du.col(actuators[i]);
    for (size_t k = 0; k < others.size(); ++k) J.col(na + int(k)) = -lin.K.col(others[k]);  // df/dq
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(J);
    if (lu.rank() < n) {
      // the null direction's largest entry: the unknown nothing holds
      const Eigen::MatrixXd kernel = lu.kernel();
      Eigen::Index k;
      kernel.col(0).cwiseAbs().maxCoeff(&k);
      const std::string what = k < na ? "input " + model.input_names[actuators[k]] + " reaches no equation"
                                      : "coordinate " + model.coordinate_names[others[k - na]] +
                                            " has no static stiffness at this pose (nothing holds it: no spring, no "
                                            "gravity moment and no actuator the controller sets)";
      throw UserError("equilibrium: the statics of model " + model.name + " are singular: " + what);
    }
    dx = lu.solve(lin.residual);
    // Newton step on f(x) = 0: x -= J^-1 f, halved until |f| decreases
    double step = 1, r_try = r;
    for (int halving = 0; halving < 30; ++halving, step *= 0.5) {
      q_try = e.q, u_try = e.u;
      for (int i = 0; i < na; ++i) u_try[actuators[i]] -= step * dx[i];
      for (size_t k = 0; k < others.size(); ++k) q_try[others[k]] -= step * dx[na + int(k)];
      r_try = residual_at(q_try, u_try);
      if (std::isfinite(r_try) && r_try < r) break;
    }
    const bool stalled = !(r_try < r);
    if (stalled) {
      // round-off: a full step below 1e-13 of the unknowns is as close as double precision gets
      double size = 1;
      for (int i = 0; i < na; ++i) size = std::max(size, std::abs(e.u[actuators[i]]));
      for (int k : others) size = std::max(size, std::abs(e.q[k]));
      if (dx.cwiseAbs().maxCoeff() <= 1e-13 * size) return e;
      break;
    }
    e.q = q_try, e.u = u_try, r = r_try;  // (lin and data hold the accepted point's Jacobians)
  }
  char text[300];
  std::snprintf(text, sizeof text,
                "equilibrium: Newton on the statics of model %s did not converge in %d iterations (residual %.3g, "
                "tolerance %.3g): the pose may be beyond what the springs and actuators can hold",
                model.name.c_str(), e.iterations, r, tolerance);
  throw UserError(text);
}

}  // namespace robomill::control
