#include "milling/process.hpp"

#include "core/error.hpp"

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

Eigen::Vector3d MillingProcess::tool_centre(double t, const Eigen::VectorXd& q,
                                            const Eigen::VectorXd& qd) {
  compute_outputs(model_, data_, t, q, qd);
  Eigen::Vector3d c = data_.output_position.col(frame_);
  c.head<2>() += path_.position(t);
  return c;
}

void MillingProcess::start(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  accepted_t_ = t;
  accepted_centre_ = tool_centre(t, q, qd);
  accepted_force_ = cutting_force(tool_, law_, surface_, spindle_angle(t), accepted_centre_, ws_);
}

void MillingProcess::evaluate(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                              Eigen::VectorXd& u) {
  const Eigen::Vector3d c = tool_centre(t, q, qd);
  const Eigen::Vector3d F = cutting_force(tool_, law_, surface_, spindle_angle(t), c, ws_);
  for (int i = 0; i < 3; ++i) u[inputs_[i]] = F[i];
}

bool MillingProcess::input_jacobians(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                     Eigen::MatrixXd& du_dq, Eigen::MatrixXd& du_dqd) {
  if (!settings_.provide_jacobian) return false;
  return force_jacobian(t, q, qd, du_dq, du_dqd);
}

bool MillingProcess::force_jacobian(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                    Eigen::MatrixXd& du_dq, Eigen::MatrixXd& du_dqd) {
  const Eigen::Vector3d c = tool_centre(t, q, qd);  // also refreshes the output Jacobian
  cutting_force(tool_, law_, surface_, spindle_angle(t), c, ws_);
  if (du_dq.rows() != model_.nu || du_dq.cols() != model_.nq) du_dq.resize(model_.nu, model_.nq);
  if (du_dqd.rows() != model_.nu || du_dqd.cols() != model_.nq) du_dqd.resize(model_.nu, model_.nq);
  du_dq.setZero();
  du_dqd.setZero();  // the force depends on the position only
  const auto J = data_.output_jacobian.block(0, frame_ * model_.nq, 3, model_.nq);
  for (int i = 0; i < 3; ++i) du_dq.row(inputs_[i]) = ws_.dforce_dcentre.row(i) * J;
  return true;
}

void MillingProcess::accept(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  const Eigen::Vector3d c = tool_centre(t, q, qd);
  accepted_force_ = cutting_force(tool_, law_, surface_, spindle_angle(t), c, ws_);
  ws_.frozen_angle = std::nan("");  // the surface changes now
  erase_swept(tool_, surface_, spindle_angle(accepted_t_), accepted_centre_.head<2>(),
              spindle_angle(t), c.head<2>(), settings_.surface_angle_step,
              settings_.surface_overlap, erase_ws_);
  accepted_t_ = t;
  accepted_centre_ = c;
}

}  // namespace robomill::milling
