#include "milling/process.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "integrators/generalized_alpha.hpp"

namespace robomill::milling {

MillingProcess::MillingProcess(const Model& model, int tool_frame, std::array<int, 3> force_inputs,
                               const Tool& tool, const CuttingLaw& law, Surface& surface,
                               double spindle_speed, ToolPath path, ProcessSettings settings)
    : model_(model),
      data_(model),
      frame_(tool_frame),
      inputs_(force_inputs),
      tool_(tool),
      law_(law),
      surface_(surface),
      speed_(spindle_speed),
      path_(std::move(path)),
      settings_(settings),
      ws_(tool) {
  ws_.freeze = true;
  if (tool_frame < 0 || tool_frame >= model.nout)
    throw UserError("model " + model.name + " has no output frame " + std::to_string(tool_frame));
  for (int i : force_inputs)
    if (i < 0 || i >= model.nu)
      throw UserError("model " + model.name + " has no input " + std::to_string(i));
  if (!(spindle_speed > 0)) throw UserError("spindle speed must be positive");
  if (surface.discs() != tool.discs)
    throw UserError("the surface has " + std::to_string(surface.discs()) + " discs, the tool " +
                    std::to_string(tool.discs));
}

void MillingProcess::place(const SpatialPlacement& placement) {
  if (!(placement.depth_limit > 0)) throw UserError("the modelled depth must be positive");
  spatial_ = true;
  placement_ = placement;
  placement_.tool_axis.normalize();
  ws_.engagement.assign(size_t(tool_.discs), 0.0);
  engagement_sum_.assign(size_t(tool_.discs), 0.0);
  engaged_steps_.assign(size_t(tool_.discs), 0.0);
}

void MillingProcess::check_axis(const Eigen::Vector3d& tool_axis, double max_tilt) {
  axis_checked_ = true;
  placement_.tool_axis = tool_axis.normalized();
  placement_.max_tilt = max_tilt;
}

Eigen::Vector3d MillingProcess::tool_centre(double t, const Eigen::VectorXd& q,
                                            const Eigen::VectorXd& qd) {
  compute_output_poses(model_, data_, t, q, qd);
  Eigen::Vector3d c = data_.output_position.col(frame_);
  if (spatial_) {
    const Eigen::Matrix3d& Rw = placement_.rotation;
    const Eigen::Vector3d axis =
        Rw.transpose() * (data_.output_rotation.block<3, 3>(0, 3 * frame_) * placement_.tool_axis);
    tilt_ = std::acos(std::clamp(-axis.z(), -1.0, 1.0));  // the tool points down into the top face
    return Rw.transpose() * (c - placement_.origin);
  }
  if (axis_checked_) {
    const Eigen::Vector3d axis = data_.output_rotation.block<3, 3>(0, 3 * frame_) * placement_.tool_axis;
    tilt_ = std::acos(std::clamp(std::abs(axis.z()), 0.0, 1.0));
  }
  c.head<2>() += path_.position(t);
  return c;
}

void MillingProcess::engage(double depth) {
  // disc k spans depths [depth_limit - (k+1) db, depth_limit - k db] below the top face. A layer
  // below the top one engages from depth_tolerance into it on (continuously, reaching 1 at its
  // bottom): tip wander that deep below a boundary cuts nothing there (the floor within the
  // tolerance), and a layer is only entered where the plunge check sees it.
  const double db = placement_.depth_limit / tool_.discs;
  const double tol = boundary_tolerance();
  for (int k = 0; k < tool_.discs; ++k) {
    const double skip = k == tool_.discs - 1 ? 0.0 : tol;
    ws_.engagement[size_t(k)] = std::clamp((depth - (placement_.depth_limit - (k + 1) * db) - skip) / (db - skip), 0.0, 1.0);
  }
}

Eigen::Vector3d MillingProcess::force_at(double t, const Eigen::Vector3d& c) {
  if (!spatial_) return cutting_force(tool_, law_, surface_, spindle_angle(t), c, ws_);
  engage(-c.z());
  force_w_ = cutting_force(tool_, law_, surface_, spindle_angle(t), c, ws_);
  return placement_.rotation * force_w_;
}

void MillingProcess::start(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  accepted_t_ = t;
  accepted_centre_ = tool_centre(t, q, qd);
  if (compliance_)  // the tip, at rest at the start
    accepted_centre_ += (spatial_ ? placement_.rotation : Eigen::Matrix3d(Eigen::Matrix3d::Identity())).transpose() * compliance_->deflection();
  accepted_force_ = force_at(t, accepted_centre_);
  if (compliance_) compliance_->start(t, accepted_force_);
}

void MillingProcess::evaluate(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                              Eigen::VectorXd& u) {
  Eigen::Vector3d c = tool_centre(t, q, qd);
  const Eigen::Vector3d F = force_at_tip(t, c);
  for (int i = 0; i < 3; ++i) u[inputs_[i]] = F[i];
}

Eigen::Vector3d MillingProcess::force_at_tip(double t, Eigen::Vector3d& c) {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
  const Eigen::Matrix3d R = spatial_ ? placement_.rotation : Eigen::Matrix3d(Eigen::Matrix3d::Identity());  // workpiece axes
  if (compliance_) compliance_->deflection_map(t, a, G), c += R.transpose() * a;
  // At the state just accepted the surface has lost what the teeth swept up to now, so the cut
  // there would find the teeth at the edge of their own swath (a third of the force on the
  // pocket): that state's force is the one it was integrated with, kept by accept(). The
  // integrator's restart at a controller sample and the output row both ask for it here.
  if (t == accepted_t_ && c == accepted_centre_) return accepted_force_;
  if (!compliance_ || G.isZero(0)) return force_at(t, c);
  struct Cut : TipForce {
    MillingProcess& p;
    double t;
    const Eigen::Matrix3d& R;
    Cut(MillingProcess& p, double t, const Eigen::Matrix3d& R) : p(p), t(t), R(R) {}
    Eigen::Vector3d at(const Eigen::Vector3d& tip) override {
      const Eigen::Vector3d F = p.force_at(t, tip);
      jacobian.noalias() = R * p.ws_.dforce_dcentre;
      return F;
    }
  } cut(*this, t, R);
  const Eigen::Vector3d base = c;
  return solve_tip_force(base, R.transpose() * G, accepted_force_, cut, c);
}

bool MillingProcess::input_jacobians(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                     Eigen::MatrixXd& du_dq, Eigen::MatrixXd& du_dqd) {
  if (!settings_.provide_jacobian) return false;
  return force_jacobian(t, q, qd, du_dq, du_dqd);
}

bool MillingProcess::force_jacobian(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                    Eigen::MatrixXd& du_dq, Eigen::MatrixXd& du_dqd) {
  compute_outputs(model_, data_, t, q, qd);  // the output Jacobian
  Eigen::Vector3d c = tool_centre(t, q, qd);
  force_at_tip(t, c);
  if (du_dq.rows() != model_.nu || du_dq.cols() != model_.nq) du_dq.resize(model_.nu, model_.nq);
  if (du_dqd.rows() != model_.nu || du_dqd.cols() != model_.nq) du_dqd.resize(model_.nu, model_.nq);
  du_dq.setZero();
  du_dqd.setZero();  // the force depends on the position only
  const auto J = data_.output_jacobian.block(0, frame_ * model_.nq, 3, model_.nq);
  // ground force per ground tool point: R dF/dc R^T in space
  dforce_ground_ = spatial_ ? Eigen::Matrix3d(placement_.rotation * ws_.dforce_dcentre * placement_.rotation.transpose())
                            : ws_.dforce_dcentre;
  if (compliance_) {  // the tip moves with the frame and by G dF: dF = D (J dq + G dF)
    Eigen::Vector3d a;
    Eigen::Matrix3d G;
    compliance_->deflection_map(t, a, G);
    dforce_ground_ = (Eigen::Matrix3d::Identity() - dforce_ground_ * G).partialPivLu().solve(dforce_ground_);
  }
  for (int i = 0; i < 3; ++i) du_dq.row(inputs_[i]) = dforce_ground_.row(i) * J;
  return true;
}

void MillingProcess::accept(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  Eigen::Vector3d c = tool_centre(t, q, qd);
  accepted_force_ = force_at_tip(t, c);
  if (!accepted_force_.allFinite())
    throw IntegrationFailure("at t = " + std::to_string(t) + " s the tool tip and the cutting force on the tool modes did not converge", t);
  if (compliance_) compliance_->accept(t, accepted_force_);
  if (spatial_ || axis_checked_) check_spatial(t, c);
  if (spatial_)
    for (int k = 0; k < tool_.discs; ++k)
      if (ws_.chip_thickness.col(k).maxCoeff() > 0) {
        engagement_sum_[size_t(k)] += ws_.engagement[size_t(k)];
        engaged_steps_[size_t(k)] += 1;
      }
  ws_.frozen_angle = std::nan("");  // the surface changes now
  erase_swept(tool_, surface_, spindle_angle(accepted_t_), accepted_centre_.head<2>(),
              spindle_angle(t), c.head<2>(), settings_.surface_angle_step,
              settings_.surface_overlap, erase_ws_, spatial_ ? &ws_.engagement : nullptr);
  accepted_t_ = t;
  accepted_centre_ = c;
}

bool MillingProcess::material_on_rings(int disc, const Eigen::Vector2d& centre,
                                       std::initializer_list<double> radii) const {
  // 16 points a ring, every other ring turned by half a step (the directions computed once)
  static const std::array<std::array<Eigen::Vector2d, 16>, 2> direction = [] {
    std::array<std::array<Eigen::Vector2d, 16>, 2> d;
    for (int turned = 0; turned < 2; ++turned)
      for (int i = 0; i < 16; ++i) {
        const double a = 2 * M_PI * (i + 0.5 * turned) / 16;
        d[size_t(turned)][size_t(i)] = Eigen::Vector2d(std::cos(a), std::sin(a));
      }
    return d;
  }();
  if (surface_.contains(disc, centre)) return true;
  int ring = 0;
  for (double r : radii) {
    for (const Eigen::Vector2d& u : direction[size_t(ring % 2)])
      if (surface_.contains(disc, centre + r * tool_.radius * u)) return true;
    ++ring;
  }
  return false;
}

bool MillingProcess::over_material(int disc, const Eigen::Vector2d& centre) const {
  return material_on_rings(disc, centre, {1.0});  // the centre and the tool's rim
}

bool MillingProcess::end_in_material(int disc, const Eigen::Vector2d& centre) const {
  // Side cutting leaves uncut material under the end face only within a feed per tooth of its
  // rim (the teeth sweep the whole circle once a tooth period); material further in is under the
  // end face, which the 2.5-D cut cannot cut: the centre and rings at 0.4 R and 0.8 R.
  return material_on_rings(disc, centre, {0.4, 0.8});
}

void MillingProcess::check_spatial(double t, const Eigen::Vector3d& c) const {
  char text[400];
  const double depth = -c.z();
  // (the tilt matters where the tool cuts: a robot settling before contact may tilt more)
  if (tilt_ > placement_.max_tilt && ws_.chip_thickness.maxCoeff() > 0) {
    std::snprintf(text, sizeof text,
                  "at t = %.9g s the tool cuts with its axis %.3g deg from the workpiece normal (limit %.3g deg): the "
                  "2.5-D cut does not apply (a tilted tool needs a 3-D stock, not modelled)",
                  t, tilt_ * 180 / M_PI, placement_.max_tilt * 180 / M_PI);
    throw IntegrationFailure(text, t);
  }
  if (!spatial_ || !(depth > 0)) return;
  if (depth > placement_.depth_limit && over_material(0, c.head<2>())) {
    std::snprintf(text, sizeof text,
                  "at t = %.9g s the tool tip is %.4g mm below the top face, deeper than the %.4g mm modelled",
                  t, depth * 1e3, placement_.depth_limit * 1e3);
    throw IntegrationFailure(text, t);
  }
  // plunging: the tool's end in a layer it has not cut under its end face (it went down into it),
  // or the tip going down faster than plunge_tolerance while its footprint meets material. Below
  // a boundary the end may wander depth_tolerance before the layer there counts (engage): then
  // the layer above it must be cut. The top face has no tolerance (nothing wanders about it).
  const double db = placement_.depth_limit / tool_.discs;
  const int tip_disc = std::clamp(int(std::floor((placement_.depth_limit - depth) / db)), 0, tool_.discs - 1);
  const double into = depth - (placement_.depth_limit - (tip_disc + 1) * db);
  const bool top = tip_disc == tool_.discs - 1;
  const int probe_disc = !top && into <= boundary_tolerance() ? tip_disc + 1 : tip_disc;
  if (end_in_material(probe_disc, c.head<2>())) {
    std::snprintf(text, sizeof text,
                  "at t = %.9g s the tool plunges: its end is %.4g mm deep in uncut material under its end face, "
                  "%.4g um into the layer from %.4g mm down (depth_tolerance = %.3g um; the 2.5-D cut has no "
                  "end-cutting edges: enter the material from the side) at x = %.4g mm, y = %.4g mm",
                  t, depth * 1e3, into * 1e6, (placement_.depth_limit - (tip_disc + 1) * db) * 1e3,
                  placement_.depth_tolerance * 1e6, c.x() * 1e3, c.y() * 1e3);
    throw IntegrationFailure(text, t);
  }
  const double descent = depth - (-accepted_centre_.z());
  if (descent > placement_.plunge_tolerance) {
    if (over_material(tip_disc, c.head<2>())) {
      std::snprintf(text, sizeof text,
                    "at t = %.9g s the tool plunges: its tip went %.3g um down into the material in one step "
                    "(allowed %.3g um); the 2.5-D cut has no end-cutting edges",
                    t, descent * 1e6, placement_.plunge_tolerance * 1e6);
      throw IntegrationFailure(text, t);
    }
  }
}

}  // namespace robomill::milling
