// robomill._robomill: the C++ side of `import robomill` (pybind11). A Model holds robomill's
// Model and a Data workspace; every evaluation checks its arguments' sizes and values first and
// raises ValueError (never an Eigen assertion or a crash). python/robomill/__init__.py adds the
// parts written in Python (reading the result files into numpy arrays and dicts).
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <complex>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "batch/sweep.hpp"
#include "core/error.hpp"
#include "core/registry.hpp"
#include "core/stop.hpp"
#include "linear/frf.hpp"
#include "linear/linearize.hpp"
#include "linear/modes.hpp"
#include "control/numerical_ik.hpp"
#include "loader.hpp"
#include "urdf_import.hpp"
#include "machining/robot_lobes.hpp"
#include "machining/robot_machining.hpp"
#include "milling/case_lobes.hpp"
#include "milling/mill_run.hpp"
#include "simulate/case_file.hpp"
#include "simulate/simulation.hpp"

namespace py = pybind11;
using robomill::UserError;

namespace {

// One model with its own workspace (not shared between threads, like robomill's Data).
class PyModel {
 public:
  explicit PyModel(robomill::Model model) : model_(std::move(model)), data_(model_) {}

  const robomill::Model& model() const { return model_; }

  Eigen::MatrixXd mass_matrix(const Eigen::VectorXd& q, double t) {
    check_state(q, nullptr, nullptr, t);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model_.nq);
    robomill::compute_dynamics(model_, data_, t, q, zero, Eigen::VectorXd::Zero(model_.nu));
    return data_.mass_matrix;
  }

  Eigen::VectorXd forces(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const std::optional<Eigen::VectorXd>& u,
                         double t) {
    const Eigen::VectorXd inputs = u ? *u : Eigen::VectorXd::Zero(model_.nu);
    check_state(q, &qd, &inputs, t);
    robomill::compute_dynamics(model_, data_, t, q, qd, inputs);
    return data_.forces;
  }

  py::dict energy(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, double t) {
    check_state(q, &qd, nullptr, t);
    robomill::compute_energy(model_, data_, t, q, qd);
    py::dict d;
    d["kinetic"] = data_.kinetic_energy;
    d["potential"] = data_.potential_energy;
    d["total"] = data_.kinetic_energy + data_.potential_energy;
    return d;
  }

  py::dict output(const std::string& name, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, double t) {
    const int k = model_.output_index(name);
    if (k < 0) throw UserError("model " + model_.name + " has no output '" + name + "'" + known(model_.output_names));
    check_state(q, &qd, nullptr, t);
    robomill::compute_outputs(model_, data_, t, q, qd);
    py::dict d;
    d["position"] = Eigen::Vector3d(data_.output_position.col(k));
    d["rotation"] = Eigen::Matrix3d(data_.output_rotation.block(0, 3 * k, 3, 3));
    d["velocity"] = Eigen::Vector3d(data_.output_velocity.col(k));
    d["angular_velocity"] = Eigen::Vector3d(data_.output_angular_velocity.col(k));
    d["jacobian"] = Eigen::MatrixXd(data_.output_jacobian.block(0, model_.nq * k, 6, model_.nq));
    return d;
  }

  // All names are checked before any value changes, so a bad call changes nothing.
  void set_parameters(const std::map<std::string, double>& values) {
    for (const auto& [name, value] : values) {
      if (model_.parameter_index(name) < 0)
        throw UserError("model " + model_.name + " has no parameter '" + name + "'" + known(model_.parameter_names));
      if (!std::isfinite(value))
        throw UserError("parameter '" + name + "' of model " + model_.name + ": " + std::to_string(value) +
                        " is not a finite number");
    }
    for (const auto& [name, value] : values) robomill::set_parameter(model_, name, value);
  }

  // The modes of the model linearized at rest, as `robomill modes` computes them.
  py::dict modes(const std::optional<Eigen::VectorXd>& q, const std::vector<std::string>& clamp,
                 const std::optional<Eigen::VectorXd>& u, double t) {
    auto lin = linearized(q, clamp, u, t);
    robomill::Modes m(*lin);
    robomill::compute_modes(*lin, m);
    std::vector<std::string> warnings = robomill::equilibrium_warnings(model_, *lin);
    warnings.insert(warnings.end(), m.warnings.begin(), m.warnings.end());
    py::dict d;
    d["frequencies_hz"] = m.frequencies_hz;
    d["shapes"] = m.shapes;
    d["retained"] = names_of(lin->retained);
    d["clamped"] = names_of(lin->clamped);
    d["residual_force"] = lin->residual;
    d["stiffness_asymmetry"] = m.stiffness_asymmetry;
    d["warnings"] = warnings;
    return d;
  }

  // The 3 x 3 receptance at an output frame, as `robomill frf` computes it (ground or frame axes,
  // an optional modal damping ratio on top of the model's own damping).
  py::dict frf(const std::string& frame, const Eigen::VectorXd& frequencies_hz, const std::optional<Eigen::VectorXd>& q,
               const std::vector<std::string>& clamp, const std::optional<Eigen::VectorXd>& u, double t,
               const std::optional<double>& damping_ratio, const std::string& axes) {
    const int k = model_.output_index(frame);
    if (k < 0) throw UserError("model " + model_.name + " has no output frame '" + frame + "'" + known(model_.output_names));
    if (axes != "ground" && axes != "tool") throw UserError("axes '" + axes + "': give ground or tool");
    if (frequencies_hz.size() < 1 || frequencies_hz.size() > 10000000)
      throw UserError("frequencies_hz: give 1 to 1e7 frequencies, not " + std::to_string(frequencies_hz.size()));
    for (Eigen::Index i = 0; i < frequencies_hz.size(); ++i)
      if (!(std::isfinite(frequencies_hz[i]) && frequencies_hz[i] >= 0))
        throw UserError("frequencies_hz[" + std::to_string(i) + "] = " + std::to_string(frequencies_hz[i]) +
                        ": frequencies must be finite and at least 0 Hz");
    if (damping_ratio && !(*damping_ratio >= 0 && *damping_ratio < 1))
      throw UserError("damping_ratio must be in [0, 1), not " + std::to_string(*damping_ratio));
    auto lin = linearized(q, clamp, u, t);
    if (damping_ratio) {
      robomill::Modes m(*lin);
      robomill::compute_modes(*lin, m);
      robomill::add_modal_damping(*lin, m, *damping_ratio);
    }
    Eigen::MatrixXd J(3, lin->size());
    robomill::frame_jacobian_translation(model_, data_, *lin, k, J);
    if (axes == "tool") J = data_.output_rotation.block<3, 3>(0, 3 * k).transpose() * J;
    robomill::FrfWorkspace ws(*lin, 3);
    const auto n = static_cast<py::ssize_t>(frequencies_hz.size());
    py::array_t<std::complex<double>> H({n, py::ssize_t(3), py::ssize_t(3)});
    auto h = H.mutable_unchecked<3>();
    int singular = 0;
    for (py::ssize_t i = 0; i < n; ++i) {
      robomill::receptance(*lin, J, 2 * M_PI * frequencies_hz[i], ws, ws.h);
      singular += ws.h.allFinite() ? 0 : 1;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) h(i, r, c) = ws.h(r, c);
    }
    std::vector<std::string> warnings = robomill::equilibrium_warnings(model_, *lin);
    if (singular > 0)
      warnings.push_back("K + iwC - w^2 M is singular at " + std::to_string(singular) +
                         " frequencies (an undamped natural frequency, or a free coordinate at 0 Hz: clamp it); "
                         "those entries are not finite");
    py::dict d;
    d["frequencies_hz"] = frequencies_hz;
    d["receptance"] = H;
    d["axes"] = axes;
    d["warnings"] = warnings;
    return d;
  }

  // The generalized forces that hold the model still at q: -f(q, 0, t, u = 0).
  Eigen::VectorXd holding_forces(const Eigen::VectorXd& q, double t) {
    check_state(q, nullptr, nullptr, t);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model_.nq);
    robomill::compute_dynamics(model_, data_, t, q, zero, Eigen::VectorXd::Zero(model_.nu));
    return -data_.forces;
  }

  // Static stiffness at an output frame's point, (J K^-1 J^T)^-1 with K the stiffness of the model
  // linearized at q (gravity's share included) on the coordinates not clamped.
  Eigen::Matrix3d tool_stiffness(const Eigen::VectorXd& q, const std::string& frame, const std::vector<std::string>& clamp,
                                 double t) {
    const int k = model_.output_index(frame);
    if (k < 0) throw UserError("model " + model_.name + " has no output frame '" + frame + "'" + known(model_.output_names));
    auto lin = linearized(q, clamp, std::nullopt, t);
    Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (lin->K + lin->K.transpose()));
    if (llt.info() != Eigen::Success)
      throw UserError("tool_stiffness: the stiffness of model " + model_.name +
                      " at this q is not positive definite on its free coordinates (a joint with no spring: clamp "
                      "the coordinates a controller or a brake holds, clamp=[...])");
    Eigen::MatrixXd J(3, lin->size());
    robomill::frame_jacobian_translation(model_, data_, *lin, k, J);
    const Eigen::Matrix3d compliance = J * llt.solve(J.transpose());
    Eigen::FullPivLU<Eigen::Matrix3d> lu(compliance);
    if (!lu.isInvertible())
      throw UserError("tool_stiffness: frame '" + frame + "' of model " + model_.name +
                      " cannot move in every direction at this q (its compliance is singular; a planar model has "
                      "none out of its plane)");
    return lu.inverse();
  }

  // Joint values that put an output frame at a pose, by the damped least-squares IK the cases use.
  Eigen::VectorXd inverse_kinematics(const std::string& frame, const py::object& pose, const std::optional<Eigen::VectorXd>& q0,
                                     const std::optional<std::vector<std::string>>& joints,
                                     const std::optional<std::vector<std::string>>& task, double tolerance, double t) {
    const int k = model_.output_index(frame);
    if (k < 0) throw UserError("model " + model_.name + " has no output frame '" + frame + "'" + known(model_.output_names));
    Eigen::Vector3d p;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    bool oriented = false;
    if (py::isinstance<py::dict>(pose)) {
      const py::dict d = pose.cast<py::dict>();
      if (!d.contains("position")) throw UserError("inverse_kinematics: a pose dict needs 'position' (3, m)");
      p = d["position"].cast<Eigen::Vector3d>();
      if (d.contains("rotation")) R = d["rotation"].cast<Eigen::Matrix3d>(), oriented = true;
    } else {
      const Eigen::MatrixXd a = pose.cast<Eigen::MatrixXd>();
      if (a.rows() == 4 && a.cols() == 4) {
        p = a.block<3, 1>(0, 3), R = a.block<3, 3>(0, 0), oriented = true;
      } else if (a.size() == 3) {
        p = Eigen::Map<const Eigen::Vector3d>(a.data());
      } else {
        throw UserError("inverse_kinematics: pose must be a position (3, m), a 4 x 4 homogeneous transform, or "
                        "{'position', 'rotation'}");
      }
    }
    if (!p.allFinite() || !R.allFinite()) throw UserError("inverse_kinematics: the pose is not finite");
    if (oriented && ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0))
      throw UserError("inverse_kinematics: the rotation is not a rotation matrix (R^T R = I, det R = 1 to 1e-6)");
    if (!(tolerance > 0 && std::isfinite(tolerance))) throw UserError("inverse_kinematics: tolerance must be > 0 m");
    Eigen::VectorXd q = q0 ? *q0 : model_.initial_q;
    check_state(q, nullptr, nullptr, t);
    robomill::control::NumericalIkSettings s;
    s.frame = k;
    s.rest = q;
    s.tolerance = tolerance;
    const std::vector<std::string> names = joints ? *joints : model_.coordinate_names;
    for (const auto& n : names) {
      const auto it = std::find(model_.coordinate_names.begin(), model_.coordinate_names.end(), n);
      if (it == model_.coordinate_names.end())
        throw UserError("inverse_kinematics: model " + model_.name + " has no coordinate '" + n + "'" + known(model_.coordinate_names));
      s.joints.push_back(int(it - model_.coordinate_names.begin()));
    }
    s.task = robomill::control::task_rows(task ? *task
                                               : (oriented ? std::vector<std::string>{"x", "y", "z", "rx", "ry", "rz"}
                                                           : std::vector<std::string>{"x", "y", "z"}));
    robomill::control::NumericalIk ik(model_, s);
    Eigen::VectorXd qj(Eigen::Index(s.joints.size()));
    for (size_t i = 0; i < s.joints.size(); ++i) qj[Eigen::Index(i)] = q[s.joints[i]];
    const auto status = ik.solve(t, p, R, qj);
    if (status != robomill::control::IkStatus::converged) {
      const char* why = status == robomill::control::IkStatus::unreachable ? "out of reach"
                        : status == robomill::control::IkStatus::singular  ? "at a singular pose"
                                                                           : "not converged in 50 iterations";
      throw UserError("inverse_kinematics: frame '" + frame + "' cannot reach " +
                      robomill::control::NumericalIk::describe(p, R) + ": " + why + " (residual " +
                      std::to_string(ik.residual()) + " m)");
    }
    for (size_t i = 0; i < s.joints.size(); ++i) q[s.joints[i]] = qj[Eigen::Index(i)];
    return q;
  }

  std::map<std::string, double> parameter_values() const {
    std::map<std::string, double> d;
    for (size_t i = 0; i < model_.parameter_names.size(); ++i) d[model_.parameter_names[i]] = model_.parameter_values[i];
    return d;
  }

 private:
  static std::string known(const std::vector<std::string>& names) {
    std::string s;
    for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
    return " (it has: " + (s.empty() ? std::string("none") : s) + ")";
  }
  void check_vector(const char* what, const Eigen::VectorXd& v, int size, const std::vector<std::string>& names) const {
    if (v.size() != size)
      throw UserError(std::string(what) + " has " + std::to_string(v.size()) + " entries; model " + model_.name +
                      " has " + std::to_string(size) + known(names));
    for (int i = 0; i < size; ++i)
      if (!std::isfinite(v[i]))
        throw UserError(std::string(what) + "[" + std::to_string(i) + "] (" + names[i] + ") is not a finite number");
  }
  void check_state(const Eigen::VectorXd& q, const Eigen::VectorXd* qd, const Eigen::VectorXd* u, double t) const {
    check_vector("q", q, model_.nq, model_.coordinate_names);
    if (qd) check_vector("qd", *qd, model_.nq, model_.coordinate_names);
    if (u) check_vector("u", *u, model_.nu, model_.input_names);
    if (!std::isfinite(t)) throw UserError("t is not a finite number");
  }

  // The linear system at (t, q, qd = 0, u): defaults the model's initial q and zero inputs.
  std::unique_ptr<robomill::LinearSystem> linearized(const std::optional<Eigen::VectorXd>& q,
                                                     const std::vector<std::string>& clamp,
                                                     const std::optional<Eigen::VectorXd>& u, double t) {
    const Eigen::VectorXd q0 = q ? *q : model_.initial_q;
    const Eigen::VectorXd u0 = u ? *u : Eigen::VectorXd::Zero(model_.nu);
    check_state(q0, nullptr, &u0, t);
    robomill::check_parameter_values(model_);
    auto lin = std::make_unique<robomill::LinearSystem>(model_, clamp);
    robomill::linearize(model_, data_, *lin, q0, u0, t);
    return lin;
  }
  std::vector<std::string> names_of(const std::vector<int>& index) const {
    std::vector<std::string> n;
    for (int i : index) n.push_back(model_.coordinate_names[i]);
    return n;
  }

  robomill::Model model_;
  robomill::Data data_;
};

// Runs `work` on a thread of its own while this one, holding the GIL between naps, watches for
// Ctrl-C: the first one calls `on_interrupt` (which asks the work to stop at its next step) and is
// raised as KeyboardInterrupt by the Python side. Rethrows what `work` threw; true if interrupted.
template <class Work, class OnInterrupt>
bool run_watching_for_ctrl_c(const Work& work, const OnInterrupt& on_interrupt) {
  std::exception_ptr error;
  std::atomic<bool> done{false};
  bool interrupted = false;
  std::thread worker([&] {
    try {
      work();
    } catch (...) {
      error = std::current_exception();
    }
    done = true;
  });
  while (!done) {
    {
      py::gil_scoped_release release;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!interrupted && PyErr_CheckSignals() != 0) {
      PyErr_Clear();
      interrupted = true;
      on_interrupt();
    }
  }
  worker.join();
  if (error) std::rethrow_exception(error);
  return interrupted;
}

// A case file run as `robomill simulate CASE --out DIR` runs it, without the progress line and the
// surface picture. Ctrl-C stops the run after its current step, as in the CLI.
py::dict simulate_case(const std::string& file, const std::string& out_dir) {
  robomill::CaseSpec spec = robomill::read_case_file(file);
  const auto machining_spec = robomill::machining::read_machining(file);
  robomill::machining::apply_to_case(machining_spec, spec);
  const robomill::Model model = robomill::load_case_model(spec);
  std::unique_ptr<robomill::machining::RobotMachining> machining;
  if (!machining_spec.empty())
    machining = std::make_unique<robomill::machining::RobotMachining>(machining_spec, spec, model);
  std::atomic<bool> stop{false};
  robomill::RunLimits limits;
  limits.stop = &stop;
  limits.progress = [&stop](double) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      PyErr_Clear();  // raised as KeyboardInterrupt by the Python side from the status
      stop = true;
    }
  };
  robomill::SimulationSummary s;
  {
    py::gil_scoped_release release;
    s = robomill::run_simulation(spec, model, out_dir, machining ? machining->inputs() : nullptr, machining.get(),
                                 limits);
    if (machining) machining->write_outputs(out_dir);  // also after a failed run: what was cut so far
  }
  py::dict d;
  d["status"] = s.status;
  d["message"] = s.message;
  d["model"] = model.name;
  return d;
}

py::dict sweep_case(const std::string& file, const std::vector<std::string>& vary, const std::string& out_dir,
                    int threads, bool summary_only, bool resume, bool fresh, double run_timeout) {
  if (vary.empty()) throw UserError("sweep: give at least one axis (KEY=FIRST:LAST:COUNT, or KEY: [values])");
  std::vector<robomill::batch::Axis> axes;
  for (const auto& v : vary) axes.push_back(robomill::batch::parse_axis(v));
  if (threads < 1) throw UserError("sweep: threads must be at least 1, not " + std::to_string(threads));
  robomill::batch::SweepSettings s;
  s.threads = threads;
  s.summary_only = summary_only;
  s.resume = resume;
  s.fresh = fresh;
  s.run_timeout = run_timeout;
  s.quiet = true;
  // Ctrl-C asks the sweep to stop as the CLI's signal handler would (the runs in flight end at their
  // current step as "interrupted", sweep.csv and summary.json are written).
  robomill::batch::SweepResult r;
  const bool interrupted = run_watching_for_ctrl_c([&] { r = robomill::batch::run_sweep(file, axes, out_dir, s); },
                                                   [] { robomill::request_stop(); });
  robomill::clear_stop_request();  // the next sweep of this process starts afresh
  py::dict d;
  d["interrupted"] = interrupted || r.interrupted;
  d["runs"] = r.runs;
  d["kept"] = r.kept;
  d["ran"] = r.ran;
  d["complete"] = r.complete;
  d["failed"] = r.failed;
  d["interrupted_runs"] = r.interrupted_runs;
  d["not_run"] = r.not_run;
  d["wall_seconds"] = r.wall_seconds;
  return d;
}

// The lobes of a milling case as `robomill lobes` computes them, without files. Ctrl-C stops between
// blocks of speeds (status "interrupted", the speeds done kept).
py::dict lobes_of_case(const std::string& file, const std::vector<double>& rpm, double depth_max,
                       const std::string& method) {
  namespace mill = robomill::milling;
  const mill::LobesPlan plan = mill::plan_lobes(file, rpm, depth_max, method);
  bool interrupted = false;
  mill::CaseLobes r;
  {
    py::gil_scoped_release release;
    r = mill::run_lobes(plan, {}, [&interrupted] {
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) {
        PyErr_Clear();  // raised as KeyboardInterrupt by the Python side from the status
        interrupted = true;
      }
      return interrupted;
    });
  }
  py::dict d;
  d["status"] = r.interrupted ? "interrupted" : "complete";
  d["method"] = plan.method_name;
  d["spindle_speed_rpm"] = Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(r.spindle_speed_rpm.data(), Eigen::Index(r.spindle_speed_rpm.size())));
  d["critical_depth_m"] = Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(r.critical_depth.data(), Eigen::Index(r.critical_depth.size())));
  d["bifurcation"] = r.bifurcation;
  if (plan.method == mill::LobesMethod::sdm || plan.method == mill::LobesMethod::fdm) {
    d["depths_m"] = Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(r.depths.data(), Eigen::Index(r.depths.size())));
    d["spectral_radius"] = r.spectral_radius;
  }
  if (plan.method == mill::LobesMethod::time_domain) {
    d["metric"] = r.metric;
    d["multiplier"] = r.multiplier;
    d["runs"] = r.runs;
  }
  return d;
}

// A milling case run as `robomill mill CASE --out DIR` runs it, without the picture; Ctrl-C ends the
// run after its current step.
py::dict mill_case(const std::string& file, const std::string& out_dir) {
  std::atomic<bool> stop{false};
  robomill::milling::MillRunStatus s;
  run_watching_for_ctrl_c([&] { s = robomill::milling::mill_case_file(file, out_dir, false, &stop); },
                          [&stop] { stop = true; });
  py::dict d;
  d["status"] = s.status;
  d["message"] = s.message;
  return d;
}

// Pose-dependent lobes of a robot milling case, as `robomill stability` computes them, without files.
py::dict robot_stability(const std::string& file, const std::vector<double>& rpm, double depth_max, int along_path,
                         const std::string& method, const std::string& controller, double at_rpm, int intervals,
                         int depth_steps, int threads) {
  namespace mach = robomill::machining;
  mach::RobotLobesSettings s;
  s.spindle_speed_rpm = rpm, s.depth_max = depth_max, s.method = method, s.along_path = along_path;
  s.at_rpm = at_rpm, s.intervals = intervals, s.depth_steps = depth_steps, s.threads = threads;
  mach::check_robot_lobes_settings(s);
  s.loop.controller = mach::parse_controller_model(controller);
  mach::RobotLobes r;
  {
    py::gil_scoped_release release;
    r = mach::robot_lobes(file, s);
  }
  py::list poses;
  for (size_t k = 0; k < r.poses.size(); ++k) {
    const mach::StabilityPose& p = r.poses[k];
    py::dict d;
    d["time_s"] = p.time;
    d["setpoint_m"] = Eigen::Vector3d(p.setpoint);
    d["feed"] = Eigen::Vector2d(p.feed);
    d["cutting"] = p.cutting;
    d["phi_start_deg"] = p.phi_start * 180 / M_PI;
    d["phi_exit_deg"] = p.phi_exit * 180 / M_PI;
    d["states"] = p.problem.system.states();
    Eigen::VectorXd depth = Eigen::VectorXd::Constant(Eigen::Index(rpm.size()), std::nan(""));
    std::vector<std::string> kind(rpm.size(), "no_cut");
    for (size_t i = 0; i < r.lobes[k].size(); ++i) depth[Eigen::Index(i)] = r.lobes[k][i].depth, kind[i] = r.lobes[k][i].kind;
    d["critical_depth_m"] = depth;
    d["bifurcation"] = kind;
    d["critical_depth_at_rpm_m"] = r.at_speed[k].depth;
    d["bifurcation_at_rpm"] = r.at_speed[k].kind;
    // the closed loop's own modes without cutting
    d["loop_eigenvalues"] = Eigen::VectorXcd(Eigen::EigenSolver<Eigen::MatrixXd>(p.loop.A, false).eigenvalues());
    poses.append(d);
  }
  py::dict d;
  d["spindle_speed_rpm"] = Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(rpm.data(), Eigen::Index(rpm.size())));
  d["at_rpm"] = r.chosen_rpm;
  d["poses"] = poses;
  d["dropped_states"] = r.dropped_states;
  d["dropped_growth_per_s"] = r.dropped_growth;
  return d;
}

}  // namespace

PYBIND11_MODULE(_robomill, m) {
  m.doc() = "robomill: equations of motion, simulation and sweeps of robot models (see docs/python.md)";
  // Model files are generated and compiled on first use, cached by their hash, like the CLI.
  robomill::install_model_file_loader();
  // A mistake in the input (exit code 2 in the CLI) is a ValueError with the CLI's message (FILE:LINE
  // where there is one); anything else robomill refuses (a model that does not compile, exit 1) a
  // RuntimeError.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const UserError& e) {
      PyErr_SetString(e.exit_code == 2 ? PyExc_ValueError : PyExc_RuntimeError, e.what());
    }
  });

  py::class_<PyModel>(m, "Model", R"(A model's equations of motion M(q, t) qdd = f(q, qd, t, u), with its own workspace.

n = len(coordinates) generalized coordinates q (rad for joint angles, m for lengths and link
deflections), nu = len(inputs) inputs u (the model file says each one's unit: V for a DC motor, N
for a force input). Arrays in and out are float64 numpy arrays; a vector has shape (n,), a matrix
(n, n). SI units throughout. Not shared between threads: load one Model per thread.)")
      .def_property_readonly("name", [](const PyModel& p) { return p.model().name; }, "the model's name (str)")
      .def_property_readonly("coordinates", [](const PyModel& p) { return p.model().coordinate_names; },
                             "names of the n generalized coordinates, in the order of q (list of str)")
      .def_property_readonly("inputs", [](const PyModel& p) { return p.model().input_names; },
                             "names of the nu inputs, in the order of u (list of str)")
      .def_property_readonly("parameters", [](const PyModel& p) { return p.model().parameter_names; },
                             "names of the parameters set_parameters() can change (list of str)")
      .def_property_readonly("outputs", [](const PyModel& p) { return p.model().output_names; },
                             "names of the output frames output(), frf() and tool_stiffness() take (list of str)")
      .def_property_readonly("parameter_values", &PyModel::parameter_values,
                             "{name: value} of the parameters now in use (SI units, as in the model file)")
      .def_property_readonly("initial_q", [](const PyModel& p) { return Eigen::VectorXd(p.model().initial_q); },
                             "the model file's initial coordinates, shape (n,), rad or m")
      .def_property_readonly("initial_qd", [](const PyModel& p) { return Eigen::VectorXd(p.model().initial_qd); },
                             "the model file's initial rates, shape (n,), rad/s or m/s")
      .def_property_readonly("source_hash", [](const PyModel& p) { return p.model().source_hash; },
                             "SHA-256 of the model file the code was generated from (hex str)")
      .def_property_readonly("generator_version", [](const PyModel& p) { return p.model().generator_version; },
                             "version of the generator that wrote the model's code (str)")
      .def("mass_matrix", &PyModel::mass_matrix, py::arg("q"), py::arg("t") = 0.0,
           R"(M(q, t): the mass matrix, shape (n, n), symmetric positive definite (kg m^2 for angles, kg for lengths).

q: shape (n,), rad or m; t: s.)")
      .def("forces", &PyModel::forces, py::arg("q"), py::arg("qd"), py::arg("u") = py::none(), py::arg("t") = 0.0,
           R"(f(q, qd, t, u): the generalized forces, shape (n,), so that M(q) qdd = f (N m for angles, N for lengths).

f holds everything but the inertia: gravity, springs and dampers, the actuators' law (a DC
motor's torque N Km (U - Kb N qd) / Ra) and the velocity-product terms -C(q, qd) qd, all with the
sign of applied forces. So the gravity torques (what the actuators must supply to hold a rigid
arm still at q) are -f(q, 0) with u = 0: gravity_torques(q).
q, qd: shape (n,), rad or m and rad/s or m/s; u: shape (nu,), the inputs' units (zeros if None); t: s.)")
      .def("gravity_torques", &PyModel::holding_forces, py::arg("q"), py::arg("t") = 0.0,
           R"(The generalized forces that hold the model at rest at q: -f(q, 0, t, u = 0), shape (n,), N m or N.

For a rigid arm these are the gravity torques the joints must supply; where the model has springs
(a joint-compliant or flexible model) their forces at q are included, as they load the
actuators too. q: shape (n,), rad or m; t: s.)")
      .def("energy", &PyModel::energy, py::arg("q"), py::arg("qd"), py::arg("t") = 0.0,
           "{'kinetic', 'potential', 'total'}: the energies in J at (q, qd, t); potential holds gravity and springs")
      .def("output", &PyModel::output, py::arg("name"), py::arg("q"), py::arg("qd"), py::arg("t") = 0.0,
           R"(An output frame at (q, qd, t), a dict:

position (3,) m and rotation (3, 3) (the frame's axes in ground, as columns); velocity (3,) m/s and
angular_velocity (3,) rad/s in ground axes; jacobian (6, n), rows vx vy vz wx wy wz, so that
[velocity, angular_velocity] = jacobian @ qd.)")
      .def("inverse_kinematics", &PyModel::inverse_kinematics, py::arg("frame"), py::arg("pose"),
           py::arg("q0") = py::none(), py::arg("joints") = py::none(), py::arg("task") = py::none(),
           py::arg("tolerance") = 1e-12, py::arg("t") = 0.0,
           R"(Coordinates q, shape (n,), that put output frame `frame` at `pose`.

pose: a position (3,) in m (the orientation left free), a 4 x 4 homogeneous transform, or
{'position': (3,), 'rotation': (3, 3)} as output() gives. Damped least-squares Newton
(docs/case-file.md, [controller] ik = "numerical"), warm-started from q0 (default initial_q);
only the coordinates named in `joints` (default all) move, the others keep q0's values. task:
the rows matched, names out of x y z rx ry rz (default x y z, with rx ry rz when a rotation is
given). tolerance: m on the residual, orientation rows weighted 1 m/rad. Raises ValueError when
the pose is out of reach, singular, or not reached in 50 iterations.)")
      .def("tool_stiffness", &PyModel::tool_stiffness, py::arg("q"), py::arg("frame"),
           py::arg("clamp") = std::vector<std::string>{}, py::arg("t") = 0.0,
           R"(Static stiffness at an output frame's point, shape (3, 3), N/m, ground axes x y z.

(J K^-1 J^T)^-1 with K the stiffness of the model linearized at rest at q (its springs and
gravity's share), J the frame's translational Jacobian, on the coordinates not named in `clamp`
(clamp the motor angles of a joint-compliant arm to get the stiffness behind locked motors).
Raises ValueError where K is not positive definite (a joint without a spring: clamp it) or the
frame cannot move in every direction. Divide by 1e6 for N/um.)")
      .def("modes", &PyModel::modes, py::arg("q") = py::none(), py::arg("clamp") = std::vector<std::string>{},
           py::arg("u") = py::none(), py::arg("t") = 0.0,
           R"(Undamped modes at rest (qd = 0) about q (default initial_q), the coordinates in `clamp` held fixed, as `robomill modes`.

A dict: frequencies_hz (m,), shapes (retained x m, mass-normalized: shapes.T @ M @ shapes = I),
retained and clamped (coordinate names), residual_force (retained,), N m or N: f at q, nonzero
when q is not an equilibrium), stiffness_asymmetry (relative), warnings (list of str). u: shape (nu,).)")
      .def("frf", &PyModel::frf, py::arg("frame"), py::arg("frequencies_hz"), py::arg("q") = py::none(),
           py::arg("clamp") = std::vector<std::string>{}, py::arg("u") = py::none(), py::arg("t") = 0.0,
           py::arg("damping_ratio") = py::none(), py::arg("axes") = "ground",
           R"(The 3 x 3 receptance (m/N) at an output frame, as `robomill frf`.

frequencies_hz: shape (k,), Hz. A dict: frequencies_hz, receptance (k, 3, 3) complex, [i, r, c] the
displacement along r per unit force along c (x y z); axes "ground" or "tool" (the frame's own
axes); warnings. damping_ratio: a modal damping ratio added to the model's own damping. q, clamp,
u and t as in modes().)")
      .def("set_parameters", &PyModel::set_parameters, py::arg("values"),
           "set parameters from {name: value} (SI units); the constants are recomputed, nothing is regenerated")
      .def("__repr__", [](const PyModel& p) {
        return "<robomill.Model " + p.model().name + ": " + std::to_string(p.model().nq) + " coordinates, " +
               std::to_string(p.model().nu) + " inputs>";
      });

  m.def(
      "load", [](const std::string& name_or_path) { return PyModel(robomill::load_model(name_or_path)); },
      py::arg("model"),
      "A Model from a shipped model's name (shipped_models()) or a model file's path (str); a model file is "
      "generated and compiled on first use and cached by its hash, as `robomill compile` does");
  m.def("shipped_models", &robomill::shipped_model_names, "The names of the models compiled into robomill (list of str), each a name load() takes");
  m.def("_simulate", &simulate_case, py::arg("case"), py::arg("out"));
  m.def("_sweep", &sweep_case, py::arg("case"), py::arg("vary"), py::arg("out"), py::arg("threads"),
        py::arg("summary_only"), py::arg("resume"), py::arg("fresh"), py::arg("run_timeout"));
  m.def("_stability", &robot_stability, py::arg("case"), py::arg("speeds_rpm"), py::arg("depth_max"),
        py::arg("along_path"), py::arg("method"), py::arg("controller"), py::arg("at_rpm"), py::arg("intervals"),
        py::arg("depth_steps"), py::arg("threads"));
  m.def(
      "_import_urdf",
      [](const std::string& file, const std::string& tool, const std::string& name,
         const std::map<std::string, double>& armature) {
        const robomill::gen::UrdfImport r = robomill::gen::import_urdf_checked(file, {tool, name, armature});
        py::dict d;
        d["name"] = r.name;
        d["toml"] = r.toml;
        d["coordinates"] = r.coordinates;
        d["bodies"] = r.bodies;
        d["warnings"] = r.warnings;
        return d;
      },
      py::arg("urdf"), py::arg("tool"), py::arg("name"), py::arg("armature"));
  m.def("_mill", &mill_case, py::arg("case"), py::arg("out"));
  m.def("_lobes", &lobes_of_case, py::arg("case"), py::arg("speeds_rpm"), py::arg("depth_max"), py::arg("method"));
  m.attr("abi_version") = ROBOMILL_ABI_VERSION;
  m.attr("__version__") = ROBOMILL_VERSION;
}
