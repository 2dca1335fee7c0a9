#include "machining/tool_modes.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <cstdio>

namespace robomill::machining {

std::string tool_mode_step_problem(const milling::ModalDynamics& modes, double step, double spindle_speed) {
  const double w = modes.max_natural_frequency();
  if (!(w > 0)) return "";
  const double period = 2 * M_PI / w, per_period = period / step;
  if (per_period >= min_steps_per_tool_mode_period * (1 - 1e-9)) return "";
  const double revolution = 2 * M_PI / spindle_speed;
  char text[400];
  std::snprintf(text, sizeof text,
                "[milling.tool_modes] the integrator step %.4g s is %.3g steps per period of the %.5g Hz tool mode; the "
                "run needs at least %g (the cutting force is linear over a step: a force at the mode's frequency keeps "
                "sinc^2(w h / 2) of its amplitude, 0.95 at 8 steps): set [milling] steps_per_revolution = %.0f or more",
                step, per_period, w / (2 * M_PI), min_steps_per_tool_mode_period,
                std::ceil(min_steps_per_tool_mode_period * revolution / period - 1e-9));
  return text;
}

SeriesToolModes::SeriesToolModes(const milling::ModalDynamics& modes) : modes_(modes.all()) {
  const int n = size();
  q_.setZero(n), v_.setZero(n), f_.setZero(n);
  maps_.resize(size_t(n));
}

void SeriesToolModes::update_maps(double h) {
  if (h == map_step_) return;
  map_step_ = h;
  for (size_t k = 0; k < modes_.size(); ++k) {
    const milling::Mode& m = modes_[k].mode;
    // Van Loan: exp([[A h, b h, 0], [0, 0, 1], [0, 0, 0]]) holds Phi = e^{A h}, the response to a
    // unit force over the step (g0 + g1) and to a unit ramp from 0 to 1 (g1), in the state
    // (q, q' / w), whose block A h has entries of the order of w h (in (q, q') they would span
    // h to w^2 h, 1e8 apart at 1.5 kHz, and the scaling and squaring would lose digits)
    const double w = m.natural_frequency();
    Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
    M(0, 1) = w * h;
    M(1, 0) = -w * h;
    M(1, 1) = -m.damping / m.mass * h;
    M(1, 2) = h / (m.mass * w);
    M(2, 3) = 1;
    const Eigen::Matrix4d E = M.exp();
    StepMap& s = maps_[k];
    s.Phi << E(0, 0), E(0, 1) / w, w * E(1, 0), E(1, 1);
    s.g1 << E(0, 3), w * E(1, 3);
    s.g0 = Eigen::Vector2d(E(0, 2), w * E(1, 2)) - s.g1;
  }
}

void SeriesToolModes::deflection_map(double t, Eigen::Vector3d& a, Eigen::Matrix3d& G) {
  a.setZero();
  G.setZero();
  const double h = t - t_;
  if (h == 0) {
    a = deflection();
    return;
  }
  update_maps(h);
  for (size_t k = 0; k < modes_.size(); ++k) {
    const StepMap& s = maps_[k];
    const Eigen::Vector3d& d = modes_[k].direction;
    const int i = int(k);
    a += d * (s.Phi(0, 0) * q_[i] + s.Phi(0, 1) * v_[i] + s.g0[0] * f_[i]);
    G.noalias() += s.g1[0] * d * d.transpose();
  }
}

Eigen::Vector3d SeriesToolModes::deflection() const {
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < modes_.size(); ++k) d += modes_[k].direction * q_[int(k)];
  return d;
}

void SeriesToolModes::start(double t, const Eigen::Vector3d& force) {
  t_ = t;
  force_ = force;
  for (size_t k = 0; k < modes_.size(); ++k) f_[int(k)] = modes_[k].direction.dot(force);
}

void SeriesToolModes::accept(double t, const Eigen::Vector3d& force) {
  const double h = t - t_;
  if (h != 0) {
    update_maps(h);
    for (size_t k = 0; k < modes_.size(); ++k) {
      const StepMap& s = maps_[k];
      const int i = int(k);
      const double f1 = modes_[k].direction.dot(force);
      const Eigen::Vector2d x = s.Phi * Eigen::Vector2d(q_[i], v_[i]) + s.g0 * f_[i] + s.g1 * f1;
      q_[i] = x[0], v_[i] = x[1];
    }
  }
  start(t, force);
}

std::vector<std::string> SeriesToolModes::column_names() const {
  std::vector<std::string> names;
  for (int k = 0; k < size(); ++k) names.push_back("tool_mode_" + std::to_string(k + 1));
  for (const char* n : {"tool_deflection_x", "tool_deflection_y", "tool_deflection_z"}) names.push_back(n);
  return names;
}

void SeriesToolModes::column_values(std::vector<double>& values) const {
  for (int k = 0; k < size(); ++k) values.push_back(q_[k]);
  const Eigen::Vector3d d = deflection();
  values.insert(values.end(), {d.x(), d.y(), d.z()});
}

}  // namespace robomill::machining
