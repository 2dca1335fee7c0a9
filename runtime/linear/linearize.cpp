#include "linear/linearize.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"

namespace robomill {

LinearSystem::LinearSystem(const Model& model, const std::vector<std::string>& clamp) {
  std::vector<bool> is_clamped(model.nq, false);
  for (const auto& name : clamp) {
    const int i = model.coordinate_index(name);
    if (i < 0) {
      std::string known;
      for (const auto& n : model.coordinate_names) known += (known.empty() ? "" : ", ") + n;
      throw UserError("cannot clamp '" + name + "': model " + model.name +
                      " has no such coordinate (it has " + known + ")");
    }
    if (is_clamped[i]) throw UserError("coordinate '" + name + "' is clamped twice");
    is_clamped[i] = true;
  }
  for (int i = 0; i < model.nq; ++i) (is_clamped[i] ? clamped : retained).push_back(i);
  if (retained.empty())
    throw UserError("every coordinate of model " + model.name + " is clamped: nothing to linearize");
  const int n = size();
  M.setZero(n, n);
  C.setZero(n, n);
  K.setZero(n, n);
  residual.setZero(n);
  q = model.initial_q;
  zero.setZero(model.nq);
}

void linearize(const Model& model, Data& data, LinearSystem& lin, const Eigen::VectorXd& q,
               const Eigen::VectorXd& u, double t) {
  if (q.size() != model.nq)
    throw UserError("model " + model.name + " has " + std::to_string(model.nq) +
                    " coordinates, the configuration has " + std::to_string(q.size()));
  if (u.size() != model.nu)
    throw UserError("model " + model.name + " has " + std::to_string(model.nu) +
                    " inputs, got " + std::to_string(u.size()));
  if (!q.allFinite() || !u.allFinite() || !std::isfinite(t))
    throw UserError("the linearization state has a non-finite value");
  lin.q = q;
  lin.t = t;
  // qdd = 0, so d(M qdd)/dq vanishes; it is kept for the form K = ∂(M qdd)/∂q − ∂f/∂q.
  compute_dynamics_and_jacobians(model, data, t, q, lin.zero, lin.zero, u);
  const int n = lin.size();
  for (int c = 0; c < n; ++c) {
    const int jc = lin.retained[c];
    for (int r = 0; r < n; ++r) {
      const int ir = lin.retained[r];
      lin.M(r, c) = data.mass_matrix(ir, jc);
      lin.C(r, c) = -data.dforces_dqd(ir, jc);
      lin.K(r, c) = data.dMqdd_dq(ir, jc) - data.dforces_dq(ir, jc);
    }
    lin.residual(c) = data.forces(jc);
  }
}

void frame_jacobian_translation(const Model& model, Data& data, const LinearSystem& lin, int frame,
                                Eigen::Ref<Eigen::MatrixXd> j) {
  if (frame < 0 || frame >= model.nout)
    throw UserError("model " + model.name + " has no output frame number " +
                    std::to_string(frame));
  if ((j.rows() != 2 && j.rows() != 3) || j.cols() != lin.size())
    throw std::invalid_argument("frame_jacobian_translation: j must be 2 or 3 x lin.size()");
  compute_outputs(model, data, lin.t, lin.q, lin.zero);
  const int offset = frame * model.nq;
  for (int c = 0; c < lin.size(); ++c)  // rows of the 6 x nq block: ground-axis velocity per unit qd
    for (int r = 0; r < j.rows(); ++r) j(r, c) = data.output_jacobian(r, offset + lin.retained[c]);
}

void frame_jacobian_xy(const Model& model, Data& data, const LinearSystem& lin, int frame,
                       Eigen::Ref<Eigen::MatrixXd> jxy) {
  if (jxy.rows() != 2 || jxy.cols() != lin.size())
    throw std::invalid_argument("frame_jacobian_xy: jxy must be 2 x lin.size()");
  frame_jacobian_translation(model, data, lin, frame, jxy);
}

std::vector<std::string> equilibrium_warnings(const Model& model, const LinearSystem& lin) {
  std::vector<std::string> w;
  if (lin.size() == 0) return w;
  Eigen::Index i;
  const double r = lin.residual.cwiseAbs().maxCoeff(&i);
  const double scale = std::max(1.0, lin.K.cwiseAbs().maxCoeff());
  if (r > 1e-9 * scale) {
    std::ostringstream s;
    s << "the configuration is not a static equilibrium (residual generalized force " << r << " on "
      << model.coordinate_names[lin.retained[i]]
      << "): the modes are those of the system held there by that force";
    w.push_back(s.str());
  }
  return w;
}

}  // namespace robomill
