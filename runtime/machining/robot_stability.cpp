#include "machining/robot_stability.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "control/gravity_compensation.hpp"
#include "control/inverse_kinematics.hpp"
#include "control/numerical_ik.hpp"
#include "core/error.hpp"
#include "linear/linearize.hpp"

namespace robomill::machining {

ControllerModel parse_controller_model(const std::string& name) {
  if (name == "continuous") return ControllerModel::continuous;
  if (name == "sampled") return ControllerModel::sampled;
  if (name == "none") return ControllerModel::none;
  throw UserError("--controller must be continuous, sampled or none, got '" + name + "'");
}

const char* controller_model_name(ControllerModel m) {
  switch (m) {
    case ControllerModel::continuous: return "continuous";
    case ControllerModel::sampled: return "sampled";
    case ControllerModel::none: return "none";
  }
  return "?";
}

void check_stability_case(const MachiningSpec& spec) {
  if (!spec.milling)
    throw UserError(spec.file + ": stability lobes need a robot milling case (a [milling] table); this case does not mill");
  const milling::ToolGeometry& tool = spec.milling->tool;
  auto refuse = [&](const std::string& what) {
    throw UserError(spec.where("milling") + ": [milling.tool] " + what +
                    ": the lobes (milling/lobes.hpp) are those of straight, evenly spaced teeth on a centred tool");
  };
  if (tool.helix_angle != 0) refuse("has a helix angle");
  if (tool.runout_offset != 0) refuse("has a runout");
  for (size_t j = 0; j < tool.pitch_angles.size(); ++j)
    if (std::abs(tool.pitch_angles[j] - 2 * M_PI / tool.teeth) > 1e-9) refuse("has uneven pitch angles");
}

namespace {

// Statics at the joint set point: the feedback coordinates held at `target`, the others and the
// actuator inputs solve f(q, 0, u) = 0 (Newton on the generated df/dq and df/du; the integral
// actions make this the loop's rest state).
void static_state(const Model& model, Data& data, double t, const std::vector<int>& feedback,
                  const Eigen::VectorXd& target, const std::vector<int>& actuators, Eigen::VectorXd& q,
                  Eigen::VectorXd& u) {
  std::vector<int> others;
  for (int i = 0; i < model.nq; ++i)
    if (std::find(feedback.begin(), feedback.end(), i) == feedback.end()) others.push_back(i);
  for (size_t i = 0; i < feedback.size(); ++i) q[feedback[i]] = target[i];
  const int n = model.nq, no = int(others.size()), na = int(actuators.size());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd J(n, no + na);
  double scale = -1, previous = std::numeric_limits<double>::infinity();
  for (int iteration = 0; iteration < 30; ++iteration) {
    compute_dynamics_and_jacobians(model, data, t, q, zero, zero, u);
    const double r = data.forces.cwiseAbs().maxCoeff();
    if (scale < 0) scale = std::max(1.0, r);  // N or N m: the unheld load, at least 1
    // The round-off of f itself: its terms are as large as |df/dq| |q| + |df/du| |u| (a stiff
    // spring anchored far from the origin: 9e8 N/m at 1.2 m on the flexible paper robot), so a
    // residual that has stopped falling below 10 eps of that is as held as f can tell.
    const double round_off = 10 * std::numeric_limits<double>::epsilon() *
                             (data.dforces_dq.cwiseAbs() * q.cwiseAbs() + data.dforces_du.cwiseAbs() * u.cwiseAbs()).maxCoeff();
    if (r <= 1e-10 * scale || (r <= round_off && r > 0.5 * previous)) return;
    previous = r;
    for (int c = 0; c < no; ++c) J.col(c) = data.dforces_dq.col(others[c]);
    for (int c = 0; c < na; ++c) J.col(no + c) = data.dforces_du.col(actuators[c]);
    const Eigen::VectorXd dx = J.completeOrthogonalDecomposition().solve(-data.forces);
    for (int c = 0; c < no; ++c) q[others[c]] += dx[c];
    for (int c = 0; c < na; ++c) u[actuators[c]] += dx[no + c];
  }
  compute_dynamics(model, data, t, q, zero, u);
  char text[200];
  std::snprintf(text, sizeof text,
                "the robot cannot be held at its set point at t = %.6g s (static residual %.3g after 30 Newton steps)", t,
                data.forces.cwiseAbs().maxCoeff());
  throw UserError(text);
}

bool point_in_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d &a = poly[i], &b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

// Whether the ray o + r d (r >= 0) meets the polygon.
bool ray_meets(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& o, const Eigen::Vector2d& d) {
  if (point_in_polygon(poly, o)) return true;
  auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); };
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d e = poly[i] - poly[j];
    const double den = cross(d, e);
    if (den == 0) continue;  // parallel: a crossing elsewhere decides
    const Eigen::Vector2d w = poly[j] - o;
    const double r = cross(w, e) / den, s = cross(w, d) / den;
    if (r >= 0 && s > 0 && s < 1) return true;  // through an edge's interior
  }
  return false;
}

}  // namespace

bool engaged_band(const std::vector<Eigen::Vector2d>& workpiece, const Eigen::Vector2d& centre,
                  const Eigen::Vector2d& feed, const Eigen::Vector2d& lateral, double radius, double& s_low,
                  double& s_high) {
  const int cells = 200;  // midpoints: a band edge on the centre line falls between two of them
  auto offset = [&](int i) { return -radius + (i + 0.5) * 2 * radius / cells; };
  auto hit = [&](double s) { return ray_meets(workpiece, centre + s * lateral, feed); };
  int first = -1, last = -1;
  for (int i = 0; i < cells; ++i)
    if (hit(offset(i))) {
      if (first < 0) first = i;
      if (last >= 0 && last != i - 1)
        throw UserError("the tool's width meets the workpiece in separate bands: not one straight cut");
      last = i;
    }
  if (first < 0) return false;
  auto edge = [&](double in, double out) {  // bisection between an engaged and a free offset
    for (int k = 0; k < 50; ++k) {
      const double mid = 0.5 * (in + out);
      (hit(mid) ? in : out) = mid;
    }
    return 0.5 * (in + out);
  };
  s_low = first == 0 ? -radius : edge(offset(first), offset(first - 1));
  s_high = last == cells - 1 ? radius : edge(offset(last), offset(last + 1));
  return true;
}

ClosedLoop linearize_closed_loop(const Model& model, const control::JointControllerSettings* ctl,
                                 const Eigen::VectorXd& q_guess, int tool_frame, std::array<int, 3> force_inputs,
                                 const LoopSettings& settings, double t) {
  Data data(model);
  Eigen::VectorXd joint_setpoint;
  std::unique_ptr<control::GravityCompensation> gravity;
  if (ctl) {
    joint_setpoint.resize(Eigen::Index(ctl->joints.size()));
    for (size_t i = 0; i < ctl->joints.size(); ++i) joint_setpoint[Eigen::Index(i)] = q_guess[ctl->joints[i]];
    if (ctl->gravity_compensation)
      gravity = std::make_unique<control::GravityCompensation>(model, ctl->joints, ctl->inputs, ctl->initial_q);
  }
  ClosedLoop loop;
  loop.q = q_guess;
  loop.u = Eigen::VectorXd::Zero(model.nu);
  const int nj = ctl ? int(ctl->joints.size()) : 0;
  const std::vector<int> feedback = ctl ? (ctl->feedback.empty() ? ctl->joints : ctl->feedback) : std::vector<int>{};
  if (ctl) {
    Eigen::VectorXd target(nj);
    if (gravity) {  // its static pose sets the feedback set points (control/joint_controller.cpp)
      Eigen::VectorXd held(nj);
      if (!gravity->solve(t, joint_setpoint, held))
        throw UserError("the gravity compensation does not converge at this pose");
      for (int i = 0; i < nj; ++i) target[i] = gravity->static_pose()[feedback[i]];
      loop.q = gravity->static_pose();
      for (int i = 0; i < nj; ++i) loop.u[ctl->inputs[i]] = held[i];
    } else {
      target = joint_setpoint;
    }
    static_state(model, data, t, feedback, target, ctl->inputs, loop.q, loop.u);
  }
  LinearSystem lin(model, {});
  linearize(model, data, lin, loop.q, loop.u, t);
  const int n = model.nq;
  Eigen::MatrixXd J(3, n);
  frame_jacobian_translation(model, data, lin, tool_frame, J);
  linearize(model, data, lin, loop.q, loop.u, t);  // data holds df/du again

  // Controller states per joint: the integral, the derivative filter (kd != 0 and a cut-off), the
  // hold's Pade state (sampled).
  const bool control = ctl && settings.controller != ControllerModel::none;
  auto integral = [&](int i) { return ctl->gains[i].ki != 0; };  // ki = 0: no state (it would sit at mu = 1)
  const double h = ctl ? 1 / ctl->sample_rate : 0;
  std::vector<double> tf(nj, 0.0);
  std::vector<int> filter_state(nj, -1);
  int d = 2 * n;
  std::vector<int> integral_state(nj, -1);
  for (int i = 0; control && i < nj; ++i)
    if (integral(i)) integral_state[i] = d++;
  for (int i = 0; control && i < nj; ++i) {
    const control::PidGains& g = ctl->gains[i];
    if (g.derivative_cutoff > 0) {
      tf[i] = 1 / (2 * M_PI * g.derivative_cutoff);
      // the backward-Euler filter's pole a = Tf/(Tf+h) per sample is e^{-h/Tf'} of a continuous one
      if (settings.controller == ControllerModel::sampled) tf[i] = -h / std::log(tf[i] / (tf[i] + h));
    }
    if (g.kd != 0 && tf[i] > 0) filter_state[i] = d++;
  }
  const bool hold = control && settings.controller == ControllerModel::sampled;
  const int hold0 = d;
  if (hold) d += nj;

  // L: the PID outputs as a function of the state, e = -dq_feedback
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(nj, d);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(d, d);
  for (int i = 0; control && i < nj; ++i) {
    const control::PidGains& g = ctl->gains[i];
    const int f = feedback[i];
    L(i, f) -= g.kp;
    if (integral_state[i] >= 0) {
      L(i, integral_state[i]) += g.ki;
      A(integral_state[i], f) = -1;  // z' = e
    }
    if (filter_state[i] >= 0) {  // D = (kd/Tf) e + w, w' = -(kd/Tf^2) e - w/Tf
      const int w = filter_state[i];
      L(i, f) -= g.kd / tf[i];
      L(i, w) += 1;
      A(w, f) = g.kd / (tf[i] * tf[i]);
      A(w, w) = -1 / tf[i];
    } else if (g.kd != 0) {  // unfiltered: D = kd e'
      L(i, n + f) -= g.kd;
    }
  }
  // The voltage the motors get: L y, or through the hold's delay e^{-s h/2} ~ (1 - sT)/(1 + sT),
  // T = h/4: v = 2 xi - L y with T xi' = L y - xi.
  Eigen::MatrixXd V = L;
  if (hold) {
    const double T = h / 4;
    V = -L;
    for (int i = 0; i < nj; ++i) {
      V(i, hold0 + i) += 2;
      A.row(hold0 + i) = L.row(i) / T;
      A(hold0 + i, hold0 + i) -= 1 / T;
    }
  }
  Eigen::MatrixXd Gu(n, nj);
  for (int i = 0; i < nj; ++i) Gu.col(i) = data.dforces_du.col(ctl->inputs[i]);
  Eigen::MatrixXd GF(n, 3);
  for (int k = 0; k < 3; ++k) GF.col(k) = data.dforces_du.col(force_inputs[k]);
  const Eigen::PartialPivLU<Eigen::MatrixXd> mass(lin.M);
  A.block(0, n, n, n).setIdentity();
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, d);  // M v' = -K dq - C v + Gu V y
  rhs.leftCols(n) = -lin.K;
  rhs.middleCols(n, n) = -lin.C;
  if (control) rhs += Gu * V;
  A.middleRows(n, n) = mass.solve(rhs);
  loop.A = A;
  loop.B_force = Eigen::MatrixXd::Zero(d, 3);
  loop.B_force.middleRows(n, n) = mass.solve(GF);
  loop.C_point = Eigen::MatrixXd::Zero(3, d);
  loop.C_point.leftCols(n) = J;
  loop.coordinates = n;
  return loop;
}

void add_series_modes(ClosedLoop& loop, const milling::ModalDynamics& modes) {
  const std::vector<milling::DirectedMode> all = modes.all();
  const int d = int(loop.A.rows()), n = int(all.size());
  if (n == 0) return;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(d + 2 * n, d + 2 * n), B(d + 2 * n, 3), C(3, d + 2 * n);
  A.topLeftCorner(d, d) = loop.A;
  B.topRows(d) = loop.B_force;
  C.leftCols(d) = loop.C_point;
  A.block(d, d + n, n, n).setIdentity();
  for (int r = 0; r < n; ++r) {  // m q'' + c q' + k q = d . F, the tip moves by d q more
    const milling::Mode& m = all[size_t(r)].mode;
    const Eigen::Vector3d& dir = all[size_t(r)].direction;
    A(d + n + r, d + r) = -m.stiffness / m.mass;
    A(d + n + r, d + n + r) = -m.damping / m.mass;
    B.row(d + r).setZero();
    B.row(d + n + r) = dir.transpose() / m.mass;
    C.col(d + r) = dir;
    C.col(d + n + r).setZero();
  }
  loop.A = A, loop.B_force = B, loop.C_point = C;
}

milling::LinearCuttingSystem cutting_system(const ClosedLoop& loop, const Eigen::Matrix<double, 2, 3>& plane) {
  // the force in the problem's axes F_p enters as F_ground = plane^T F_p; X_p = plane X_ground
  milling::LinearCuttingSystem s;
  s.A = loop.A;
  s.B = loop.B_force * plane.transpose();
  s.C = plane * loop.C_point;
  s.directions = {0, 1};
  return s;
}

int reduce_to_cut(milling::LinearCuttingSystem& s, double* dropped_growth) {
  // Reachable from the force: j -> i when A(i, j) != 0, from the states B drives; observable: the
  // states that reach one C reads. Structural zeros are exact in the generated code (a planar
  // robot's out-of-plane coordinates do not enter its in-plane rows at all) unless the statics
  // leave round-off in the out-of-plane coordinates: with the paper's 9e8 N/m spring on the
  // flexible robot that gives couplings 1e-35 times their row's largest entry. An entry below
  // eps^2 of the largest in its row and column (B: in B) is such round-off, not a coupling.
  const int d = s.states();
  const double negligible = std::pow(std::numeric_limits<double>::epsilon(), 2);
  const Eigen::VectorXd row_max = s.A.cwiseAbs().rowwise().maxCoeff(), col_max = s.A.cwiseAbs().colwise().maxCoeff().transpose();
  Eigen::MatrixXd A = s.A;
  for (int j = 0; j < d; ++j)
    for (int i = 0; i < d; ++i)
      if (std::abs(A(i, j)) <= negligible * std::max(row_max[i], col_max[j])) A(i, j) = 0;
  const double b_max = s.B.cwiseAbs().maxCoeff(), c_max = s.C.cwiseAbs().maxCoeff();
  // Marks every state linked to a marked one, `forward`: j -> i when A(i, j) != 0, else i -> j.
  auto closure = [&](std::vector<char>& mark, bool forward) {
    std::vector<int> stack;
    for (int i = 0; i < d; ++i)
      if (mark[i]) stack.push_back(i);
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      for (int l = 0; l < d; ++l)
        if (!mark[l] && (forward ? A(l, k) : A(k, l)) != 0) mark[l] = 1, stack.push_back(l);
    }
  };
  std::vector<char> reached(d, 0), seen(d, 0);
  for (int i = 0; i < d; ++i) {
    reached[i] = s.B.row(i).cwiseAbs().maxCoeff() > negligible * b_max;
    seen[i] = s.C.col(i).cwiseAbs().maxCoeff() > negligible * c_max;
  }
  closure(reached, true);
  closure(seen, false);
  std::vector<int> keep, drop;
  for (int i = 0; i < d; ++i) (reached[i] && seen[i] ? keep : drop).push_back(i);
  if (dropped_growth) {
    *dropped_growth = -std::numeric_limits<double>::infinity();
    if (!drop.empty()) {
      Eigen::MatrixXd Ad(drop.size(), drop.size());
      for (size_t r = 0; r < drop.size(); ++r)
        for (size_t c = 0; c < drop.size(); ++c) Ad(r, c) = s.A(drop[r], drop[c]);
      // an undamped mode's round-off (damping ratio of order 1e-11) is not growth
      const Eigen::VectorXcd lambda = Eigen::EigenSolver<Eigen::MatrixXd>(Ad, false).eigenvalues();
      for (Eigen::Index i = 0; i < lambda.size(); ++i)
        if (lambda[i].real() > 1e-8 * std::abs(lambda[i])) *dropped_growth = std::max(*dropped_growth, lambda[i].real());
    }
  }
  if (drop.empty()) return 0;
  milling::LinearCuttingSystem r;
  const int k = int(keep.size()), p = int(s.C.rows());
  r.A.resize(k, k);
  r.B.resize(k, s.B.cols());
  r.C.resize(p, k);
  for (int a = 0; a < k; ++a) {
    for (int b = 0; b < k; ++b) r.A(a, b) = s.A(keep[a], keep[b]);
    r.B.row(a) = s.B.row(keep[a]);
    r.C.col(a) = s.C.col(keep[a]);
  }
  r.directions = s.directions;
  s = std::move(r);
  return int(drop.size());
}

std::vector<StabilityPose> stability_poses(const MachiningSpec& spec, const CaseSpec& cs, const Model& model,
                                           int count, const LoopSettings& settings) {
  check_stability_case(spec);
  const MillingSpec& m = *spec.milling;
  RobotMachining job(spec, cs, model, true);  // every name and value checked as for a run
  const control::JointControllerSettings* ctl = job.controller() ? &job.controller()->settings() : nullptr;
  const int frame = model.output_index(m.tool_frame);
  std::array<int, 3> forces;
  for (int k = 0; k < 3; ++k) forces[k] = model.input_index(m.forces[k]);
  Eigen::VectorXd q0, qd0;
  initial_state(model, cs, q0, qd0);

  // Times: the initial pose, or `count` set points from the motion's start to its end.
  std::vector<double> times;
  if (count == 0) {
    times.push_back(0);
  } else {
    if (!ctl || (ctl->trajectory.velocity.norm() == 0 && !ctl->trajectory.toolpath))
      throw UserError(spec.where("controller") + ": --along-path needs a [controller] with a [trajectory] that moves the set point");
    const control::LineTrajectory& path = ctl->trajectory;
    const double t0 = path.start_time;
    double t1 = cs.duration;
    if (path.toolpath) t1 = std::min(t1, t0 + path.toolpath->duration());
    else if (path.duration > 0) t1 = std::min(t1, t0 + path.duration);
    if (!(t1 > t0)) throw UserError(spec.file + ": the set point does not move before the case ends (duration)");
    for (int k = 0; k < count; ++k) times.push_back(count == 1 ? t0 : t0 + (t1 - t0) * k / (count - 1));
  }

  std::unique_ptr<control::NumericalIk> ik;
  if (ctl && ctl->ik == control::IkMethod::numerical) ik = std::make_unique<control::NumericalIk>(model, ctl->numerical);
  const Eigen::Matrix3d Rw = m.box ? m.pose_rotation : Eigen::Matrix3d::Identity();
  const Eigen::Vector3d Ow = m.box ? m.pose_origin
                                   : Eigen::Vector3d(m.workpiece_origin.x(), m.workpiece_origin.y(), 0.0);
  const double radius = m.tool.diameter / 2;
  const double sense = m.tool.rotation == milling::Rotation::clockwise ? 1.0 : -1.0;
  Data data(model);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nq);

  std::vector<StabilityPose> poses;
  Eigen::VectorXd qj;
  if (ctl) {
    qj.resize(Eigen::Index(ctl->joints.size()));
    for (size_t i = 0; i < ctl->joints.size(); ++i) qj[Eigen::Index(i)] = q0[ctl->joints[i]];
  }
  Eigen::VectorXd q = q0;
  for (double t : times) {
    StabilityPose pose;
    pose.time = t;
    char where_c[120];
    std::snprintf(where_c, sizeof where_c, "%s: at t = %.6g s along the set point: ", spec.file.c_str(), t);
    const std::string where = where_c;
    // The inverse kinematics' joint set point (warm start: the previous pose), before the first
    // sample the initial joints.
    if (ctl && t >= ctl->start_time) {
      const Eigen::Vector3d p = ctl->trajectory.position(t);
      if (ctl->ik == control::IkMethod::planar3r) {
        Eigen::Vector3d sol;
        if (!control::inverse_kinematics(ctl->arm, p.x(), p.y(), ctl->planar_angle, ctl->elbow, sol))
          throw UserError(where + std::string("the set point is out of reach of the planar 3R arm"));
        for (int i = 0; i < 3; ++i) qj[i] = sol[i] + 2 * M_PI * std::round((qj[i] - sol[i]) / (2 * M_PI));
      } else if (ik->solve(t, p, ctl->trajectory.rotation, qj) != control::IkStatus::converged) {
        throw UserError(where + std::string("the inverse kinematics finds no joint set point (") +
                        control::NumericalIk::describe(p, ctl->trajectory.rotation) + ")");
      }
    }
    pose.joint_setpoint = qj;
    if (ctl)
      for (size_t i = 0; i < ctl->joints.size(); ++i) q[ctl->joints[i]] = qj[Eigen::Index(i)];
    try {
      pose.loop = linearize_closed_loop(model, ctl, q, frame, forces, settings, t);
      add_series_modes(pose.loop, m.tool_modes);
    } catch (const UserError& e) {
      throw UserError(where + e.what());
    }
    q = pose.loop.q;
    compute_outputs(model, data, t, pose.loop.q, zero);
    pose.setpoint = data.output_position.col(frame);

    // Feed: the set point's direction of motion (the next motion when it rests here); without a
    // controller, the tool frame's own motion at rest (a model that feeds itself, as a carriage).
    Eigen::Vector3d v = data.output_velocity.col(frame);
    if (!ctl && v.norm() == 0) {  // the frame's explicit motion in time, q held
      compute_outputs(model, data, t + 1e-3, pose.loop.q, zero);
      v = data.output_position.col(frame) - pose.setpoint;
      compute_outputs(model, data, t, pose.loop.q, zero);
    }
    if (ctl) {
      pose.setpoint = ctl->trajectory.position(t);
      v.setZero();
      for (double dt = 1e-3; dt < 2 * (cs.duration + 1) && v.norm() == 0; dt *= 2)
        v = ctl->trajectory.position(t + dt) - pose.setpoint;
    }
    const Eigen::Vector3d vw = Rw.transpose() * v;
    // a set point that does not move in the workpiece's plane (plunge, retract, end of path) has no
    // side cut: the pose is kept as not cutting
    const bool feeds = vw.head<2>().norm() > 1e-9 * std::max(vw.norm(), 1e-300);
    if (feeds) pose.feed = vw.head<2>().normalized();
    // The problem's axes (milling/lobes.hpp): x along the feed, y such that the tool turns clockwise
    // about x cross y: a counter-clockwise tool mirrors y.
    const Eigen::Vector2d lateral = sense * Eigen::Vector2d(-pose.feed.y(), pose.feed.x());
    pose.plane.row(0) = (Rw * Eigen::Vector3d(pose.feed.x(), pose.feed.y(), 0)).transpose();
    pose.plane.row(1) = (Rw * Eigen::Vector3d(lateral.x(), lateral.y(), 0)).transpose();

    // The tool axis must be normal to the cutting plane.
    const Eigen::Vector3d axis = data.output_rotation.block<3, 3>(0, 3 * frame) * m.tool_axis;
    const Eigen::Vector3d normal = Rw.col(2);
    const double tilt = std::acos(std::min(1.0, std::abs(axis.dot(normal)) / axis.norm()));
    if (tilt > m.max_tilt) {
      char text[200];
      std::snprintf(text, sizeof text,
                    "the tool axis is %.3g deg from the workpiece normal (max_tilt_deg %.3g): the lobes are those of a "
                    "cut in the plane normal to the tool axis",
                    tilt * 180 / M_PI, m.max_tilt * 180 / M_PI);
      throw UserError(where + text);
    }

    // Immersion from the band of the tool's width that meets the uncut workpiece ahead.
    const Eigen::Vector3d cw = Rw.transpose() * (pose.setpoint - Ow);
    double s_low = 0, s_high = 0;
    pose.cutting = feeds && (!m.box || cw.z() <= 0) && engaged_band(m.workpiece, cw.head<2>(), pose.feed, lateral, radius,
                                                          s_low, s_high);
    if (pose.cutting) {
      pose.phi_start = std::acos(std::clamp(s_high / radius, -1.0, 1.0));
      pose.phi_exit = std::acos(std::clamp(s_low / radius, -1.0, 1.0));
      pose.cutting = pose.phi_exit > pose.phi_start;
    }
    pose.problem.system = cutting_system(pose.loop, pose.plane);
    pose.dropped_states = reduce_to_cut(pose.problem.system, &pose.dropped_growth);
    pose.problem.teeth = m.tool.teeth;
    pose.problem.Kt = m.law.Ktc;
    pose.problem.Kn = m.law.Krc;
    pose.problem.phi_start = pose.phi_start;
    pose.problem.phi_exit = pose.phi_exit;
    poses.push_back(std::move(pose));
  }
  return poses;
}

}  // namespace robomill::machining
