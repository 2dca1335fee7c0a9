// The run of a robot case: the controller and the cut as input providers, the output columns and
// the summary. The tables are read in robot_machining_case.cpp.
#include "machining/robot_machining.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <algorithm>

#include "core/error.hpp"
#include "core/parameter_checks.hpp"
#include "core/toml_input.hpp"
#include "milling/case_file.hpp"
#include "machining/predicted_cut.hpp"
#include "milling/chatter.hpp"

namespace robomill::machining {

RobotMachining::RobotMachining(const MachiningSpec& spec, const CaseSpec& cs, const Model& model, bool linearized) {
  auto fail = [&](const std::string& key, const std::string& what) {
    throw UserError(spec.where(key) + ": " + what);
  };
  auto coordinate = [&](const std::string& name) {
    int i = model.coordinate_index(name);
    if (i < 0) fail("controller.joints", "[controller] model " + model.name + " has no coordinate '" + name + "'");
    return i;
  };
  auto input = [&](const std::string& name, const std::string& key) {
    int i = model.input_index(name);
    if (i < 0) fail(key, "[" + key.substr(0, key.find('.')) + "] model " + model.name + " has no input '" + name + "'");
    return i;
  };
  Eigen::VectorXd q0, qd0;
  initial_state(model, cs, q0, qd0);
  if (spec.controller) {
    const ControllerSpec& c = *spec.controller;
    control::JointControllerSettings s;
    for (const std::string& j : c.joints) s.joints.push_back(coordinate(j));
    for (const std::string& a : c.actuators) s.inputs.push_back(input(a, "controller.actuators"));
    for (const std::string& f : c.feedback) {
      const int i = model.coordinate_index(f);
      if (i < 0) fail("controller.feedback", "[controller] model " + model.name + " has no coordinate '" + f + "'");
      s.feedback.push_back(i);
    }
    for (const std::string& j : c.joints) joint_names_.push_back(j);
    s.gains = c.gains;
    s.sample_rate = c.sample_rate;
    s.start_time = c.start_time;
    s.ik = c.ik;
    s.gravity_compensation = c.gravity_compensation;
    s.feedforward = c.feedforward;
    s.deflection_compensation = c.deflection_compensation;
    if (c.deflection_compensation && !spec.milling)
      fail("controller.deflection_compensation", "[controller] deflection_compensation needs [milling]: its sensor measures the cutting force");
    s.deflection_force = c.deflection_force;
    if (c.deflection_compensation && c.deflection_force == control::DeflectionForce::predicted)
      s.prediction = predicted_cut(*spec.milling, [&](const std::string& what) { fail("controller.deflection_compensation", what); });
    s.force_filter_hz = c.force_filter_hz;
    s.force_compensation = c.force_compensation;
    s.force_loop = c.force_loop;
    if ((c.force_compensation || c.force_loop) && !spec.milling)
      fail(c.force_loop ? "controller.force" : "controller.force_compensation",
           "[controller] force control needs [milling]: its sensor measures the cutting force");
    const std::string frame_name = !c.tool_frame.empty() ? c.tool_frame : spec.milling ? spec.milling->tool_frame : "tcp";
    const int frame = model.output_index(frame_name);
    if (frame < 0)
      fail(c.tool_frame.empty() ? "controller" : "controller.tool_frame",
           "[controller] model " + model.name + " has no output frame '" + frame_name + "' to put the set point on");
    // the set point starts at the tool frame's initial pose
    Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nq);
    Data data(model);
    compute_outputs(model, data, 0, q0, zero);
    trajectory_.start = data.output_position.col(frame);
    trajectory_.rotation = data.output_rotation.block<3, 3>(0, 3 * frame);
    trajectory_.velocity = c.velocity;
    trajectory_.start_time = motion_start_time(c);
    trajectory_.duration = c.motion_duration;
    // The program frame of a toolpath: the workpiece's (a box's pose; a planar workpiece's origin
    // at z = 0), else the base frame.
    if (spec.milling && spec.milling->box) {
      trajectory_.frame_origin = spec.milling->pose_origin;
      trajectory_.frame_rotation = spec.milling->pose_rotation;
    } else if (spec.milling) {
      trajectory_.frame_origin = Eigen::Vector3d(spec.milling->workpiece_origin.x(), spec.milling->workpiece_origin.y(), 0);
    }
    const Eigen::Vector3d start_in_frame = trajectory_.frame_rotation.transpose() * (trajectory_.start - trajectory_.frame_origin);
    if (!c.toolpath.empty()) {
      try {
        trajectory_.toolpath = std::make_shared<const control::Toolpath>(
            control::Toolpath::read(c.toolpath, start_in_frame, c.toolpath_limits));
      } catch (const UserError& e) {
        fail("trajectory.toolpath", e.what());
      }
      warn_short_moves(*trajectory_.toolpath, c.toolpath_limits.acceleration);
    } else if (spec.milling && spec.milling->box) {
      // a line cut: its tip `axial_depth` below the top face from the start
      Eigen::Vector3d start = start_in_frame;
      start.z() = -spec.milling->axial_depth;
      trajectory_.start = trajectory_.frame_origin + trajectory_.frame_rotation * start;
    }
    if (c.ik == control::IkMethod::planar3r) {
      if (c.link_lengths) {
        s.arm = control::Planar3R{(*c.link_lengths)[0], (*c.link_lengths)[1], (*c.link_lengths)[2]};
      } else {
        double L[3];
        const char* names[3] = {"L1", "L2", "L3"};
        for (int i = 0; i < 3; ++i) {
          int p = model.parameter_index(names[i]);
          if (p < 0) fail("controller", std::string("[controller] needs 'link_lengths': model ") + model.name + " has no parameter " + names[i]);
          L[i] = model.parameter_values[p];
        }
        s.arm = control::Planar3R{L[0], L[1], L[2]};
      }
      s.elbow = std::sin(q0[s.joints[1]]) < 0 ? -1 : 1;  // stay on the initial configuration's branch
      // the set point from the closed-form forward kinematics, as the algebraic IK inverts it
      const Eigen::Vector3d pose = control::forward_kinematics(
          s.arm, Eigen::Vector3d(q0[s.joints[0]], q0[s.joints[1]], q0[s.joints[2]]));
      trajectory_.start.head<2>() = pose.head<2>();
      trajectory_.rotation = Eigen::AngleAxisd(pose[2], Eigen::Vector3d::UnitZ()).toRotationMatrix();
      s.planar_angle = pose[2];
    } else {
      s.numerical = c.numerical;
      s.numerical.frame = frame;
      // Planar or spatial: a model whose tool frame cannot move along z nor turn about x or y (at
      // the initial pose, through the controlled joints) is planar and gets the task x, y, rz.
      const int nq = model.nq;
      double out_of_plane = 0, in_plane = 0;
      for (int j : s.joints)
        for (int r = 0; r < 6; ++r) {
          const double v = std::abs(data.output_jacobian(r, frame * nq + j));
          (r == 2 || r == 3 || r == 4 ? out_of_plane : in_plane) += v;
        }
      if (!c.task.empty()) {
        s.numerical.task = control::task_rows(c.task);
      } else if (out_of_plane <= 1e-12 * in_plane) {
        s.numerical.task = {0, 1, 5};
      } else {
        s.numerical.task = {0, 1, 2, 3, 4, 5};
      }
      if (s.numerical.task.size() > s.joints.size())
        fail(c.task.empty() ? "controller" : "controller.task",
             "[controller] the tool frame of model " + model.name + " moves in space (" +
                 std::to_string(s.numerical.task.size()) + " task rows) but the controller has only " +
                 std::to_string(s.joints.size()) + " joints: give 'task' (e.g. [\"x\", \"y\", \"z\"])");
      task_ = s.numerical.task;
    }
    s.trajectory = trajectory_;
    s.initial_q = q0;
    if (cs.equilibrium) {
      if (int(cs.equilibrium_inputs.size()) != model.nu)
        throw std::logic_error("RobotMachining: [initial] equilibrium = true is solved by apply_to_case first");
      s.hold.resize(int(s.inputs.size()));
      for (size_t i = 0; i < s.inputs.size(); ++i) s.hold[int(i)] = cs.equilibrium_inputs[s.inputs[i]];
    }
    if (spec.milling) s.force_frame = model.output_index(spec.milling->tool_frame);  // where the force acts
    try {
      controller_ = std::make_unique<control::JointController>(model, s);
    } catch (const UserError& e) {
      const std::string what = e.what();
      fail(what.rfind("feedforward", 0) == 0               ? "controller.feedforward"
           : what.rfind("deflection_compensation", 0) == 0 ? "controller.deflection_compensation"
           : c.gravity_compensation           ? "controller.gravity_compensation"
                                              : "controller",
           "[controller] " + what);
    }
    controller_->start(0, q0, qd0);
    // with a force sensor the controller samples after the cut's step (below)
    if (!controller_->force_sensor()) stack_.add(controller_.get());
  }
  if (spec.milling) {
    const MillingSpec& m = *spec.milling;
    if (cs.integrator.method == "cvode")
      fail("milling", "[milling] needs a fixed-step integrator (generalized-alpha or trapezoidal): the surface is cut once per accepted step");
    const double revolution = 2 * M_PI / m.spindle_speed;
    if (cs.integrator.step > revolution / 30 * (1 + 1e-9)) {
      char msg[200];
      std::snprintf(msg, sizeof msg,
                    "[milling] at %g rpm the step must be at most %g s (30 steps per revolution, seed "
                    "Section II.C), got %g s",
                    m.spindle_speed * 30 / M_PI, revolution / 30, cs.integrator.step);
      fail("milling.spindle_speed_rpm", msg);
    }
    const int frame = model.output_index(m.tool_frame);
    if (frame < 0) fail("milling.tool_frame", "[milling] model " + model.name + " has no output frame '" + m.tool_frame + "'");
    std::array<int, 3> forces;
    for (int i = 0; i < 3; ++i) forces[i] = input(m.forces[i], "milling.forces");
    // The tool modes in series at the tool point, integrated inside the robot's step (tool_modes.hpp)
    if (m.tool_modes.size() > 0 && !linearized) {
      if (m.dexel)
        fail("milling.tool_modes",
             "[milling.tool_modes] in a time-domain run take the layered surface so far (their tip and force are solved "
             "in its cut, milling/tip_compliance.hpp): leave them out with stock = \"dexel\", or use `robomill stability`");
      const std::string problem = tool_mode_step_problem(m.tool_modes, cs.integrator.step, m.spindle_speed);
      if (!problem.empty()) fail("milling.tool_modes", problem);
      tool_modes_ = std::make_unique<SeriesToolModes>(m.tool_modes);
    }
    if (m.dexel)
      make_dexel(spec, model, frame, forces, q0, qd0);
    else
      make_layered(spec, model, frame, forces, q0, qd0);
    stack_.add(workpiece_.get());
    if (controller_ && controller_->force_sensor()) {
      controller_->set_force_source(&workpiece_->accepted_force(), 0);
      stack_.add(controller_->force_sensor());
      stack_.add(controller_.get());
    }
    recorder_ = std::make_unique<Recorder>(model, frame, *workpiece_, 2 * M_PI / (m.tool.teeth * m.spindle_speed));
    recorder_->tip = tool_modes_ != nullptr;
    if (trajectory_.toolpath && !trajectory_.toolpath->segments().empty()) {
      recorder_->toolpath = trajectory_.toolpath.get();
      recorder_->motion_start = trajectory_.start_time;
      recorder_->in_plane = !workpiece_->spatial();
    }
    stack_.add(recorder_.get());
  }
}

void RobotMachining::make_layered(const MachiningSpec& spec, const Model& model, int frame, const std::array<int, 3>& forces,
                                  const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0) {
  auto fail = [&](const std::string& key, const std::string& what) { throw UserError(spec.where(key) + ": " + what); };
  const MillingSpec& m = *spec.milling;
  milling::Tool tool;
  // in space the discs are layers of the box down to the modelled depth
  // (by default two layers of axial_depth + depth_tolerance: no boundary within the tolerance
  // below the programmed depth, where the tip wanders)
  const double depth_limit = !m.box ? m.axial_depth
                             : m.max_depth > 0 ? m.max_depth
                                               : std::min(2 * (m.axial_depth + m.depth_tolerance), m.box->z());
  try {
    tool = milling::make_tool(m.tool, depth_limit, m.max_disc_thickness);
  } catch (const UserError& e) {
    fail("milling.axial_depth", std::string("[milling] ") + e.what());
  }
  try {  // (a workpiece too large for its grid is told at the workpiece)
    milling::Surface::check_grid(m.workpiece, tool.discs, tool.radius / 4);
  } catch (const UserError& e) {
    fail("milling.workpiece", std::string("[milling] ") + e.what());
  }
  auto surface = std::make_unique<milling::Surface>(m.workpiece, tool.discs, tool.radius / 4);
  MachiningScene scene;
  scene.tool_frame = m.tool_frame;
  scene.tool_axis = m.tool_axis;
  scene.tool_radius = tool.radius;
  scene.depth_limit = depth_limit;
  scene.axial_depth = m.axial_depth;
  scene.discs = tool.discs;
  scene.box = m.box.has_value();
  if (m.box) {
    scene.size = *m.box;
    scene.origin = m.pose_origin;
    scene.rotation = m.pose_rotation;
  } else {
    const auto& w = m.workpiece;  // Surface::rectangle(width, height): [0, width] x [-height, 0]
    double lx = 0, ly = 0;
    for (const auto& p : w) lx = std::max(lx, p.x()), ly = std::max(ly, -p.y());
    scene.size = Eigen::Vector3d(lx, ly, 0);
    scene.origin = Eigen::Vector3d(m.workpiece_origin.x(), m.workpiece_origin.y(), 0);
  }
  scene_ = scene;
  milling::ProcessSettings ps;
  ps.surface_angle_step = m.surface_angle_step;
  // the model's tool frame is in the base frame; the surface lives in workpiece coordinates
  auto process = std::make_unique<milling::MillingProcess>(
      model, frame, forces, tool, m.law, *surface, m.spindle_speed,
      m.box ? milling::ToolPath() : milling::ToolPath::fixed(-m.workpiece_origin), ps);
  char text[300];
  if (m.box) {
    milling::SpatialPlacement placement;
    placement.rotation = m.pose_rotation;
    placement.origin = m.pose_origin;
    placement.tool_axis = m.tool_axis;
    placement.depth_limit = depth_limit;
    placement.max_tilt = m.max_tilt;
    placement.plunge_tolerance = m.plunge_tolerance > 0 ? m.plunge_tolerance : 0.1 * tool.disc_thickness;
    placement.depth_tolerance = m.depth_tolerance;
    process->place(placement);
  } else {
    process->check_axis(m.tool_axis, m.max_tilt);
  }
  const Eigen::Vector3d c0 = process->tool_centre(0, q0, qd0);
  if (process->tilt() > m.max_tilt) {
    std::snprintf(text, sizeof text,
                  "[milling] the tool axis starts %.3g deg from the workpiece normal (limit max_tilt_deg = %.3g): the "
                  "2.5-D cut needs the tool along the normal (check 'tool_axis' and the pose)",
                  process->tilt() * 180 / M_PI, m.max_tilt * 180 / M_PI);
    fail(m.box ? "milling.workpiece_pose" : "milling.tool_axis", text);
  }
  if (m.box && -c0.z() > m.depth_tolerance) {  // (within the tolerance of the top face: on it)
    const double db = depth_limit / tool.discs;
    const int tip_disc = std::clamp(int(std::floor((depth_limit + c0.z() + m.depth_tolerance) / db)), 0, tool.discs - 1);
    if (-c0.z() > depth_limit || process->footprint_in_material(tip_disc, c0.head<2>())) {
      std::snprintf(text, sizeof text,
                    "[milling] the tool starts inside the material (its tip %.4g mm below the top face, over the "
                    "workpiece): start it above the top face or beside the workpiece (plunging is not modelled)",
                    -c0.z() * 1e3);
      fail("milling.workpiece_pose", text);
    }
  }
  surface_ = surface.get();
  if (tool_modes_) process->set_tip_compliance(tool_modes_.get());
  workpiece_ = stock::make_layered_workpiece(std::move(surface), std::move(process));
  workpiece_->start(0, q0, qd0);
}

namespace {
// The run's choice of cut on the dexel stock, said once (docs/stock.md, "Robot runs").
std::string dexel_cut_models(const stock::PlacedStock& p, const control::LineTrajectory& traj,
                             const std::vector<int>& descents) {
  const Eigen::Vector3d axis = p.nominal_axis.isZero() ? Eigen::Vector3d::UnitZ() : p.nominal_axis;
  char text[400];
  if (p.shape.shape != stock::EndShape::flat)
    return std::string("the dexel stock's cut: the general edge model (end teeth included) throughout: a ") +
           (p.shape.shape == stock::EndShape::ball ? "ball" : "bull-nose") + " end mill";
  const double tilt = std::acos(std::clamp(axis.normalized().z(), -1.0, 1.0));
  if (stock::general_model_throughout(p, axis)) {
    std::snprintf(text, sizeof text,
                  "the dexel stock's cut: the general edge model (end teeth included) throughout: the programmed tool "
                  "axis is %.3g deg off the workpiece normal (beyond %.3g deg, where the end edge cuts the floor)",
                  tilt * 180 / M_PI, stock::max_untilted_angle(p) * 180 / M_PI);
    return text;
  }
  std::string where;
  if (traj.toolpath) {
    for (int line : descents) where += (where.empty() ? "" : ", ") + std::to_string(line);
    where = where.empty() ? std::string("no line of ") + traj.toolpath->file + " goes down"
                          : traj.toolpath->file + " line" + (descents.size() > 1 ? "s " : " ") + where +
                                " (going down along the tool axis, or the move after such a descent)";
  } else {
    where = p.programmed_descent ? "a descending [trajectory] velocity" : "no programmed motion";
  }
  std::snprintf(text, sizeof text,
                "the dexel stock's cut: the row-aligned flank cut of a vertical flat end mill (no end-edge force), the "
                "general edge model (end teeth) where the program descends: %s; and any step whose axis wanders past "
                "%.3g deg",
                where.c_str(), stock::max_untilted_angle(p) * 180 / M_PI);
  return text;
}
}  // namespace

void RobotMachining::make_dexel(const MachiningSpec& spec, const Model& model, int frame, const std::array<int, 3>& forces,
                                const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0) {
  auto fail = [&](const std::string& key, const std::string& what) { throw UserError(spec.where(key) + ": " + what); };
  const MillingSpec& m = *spec.milling;  // a box (the reader refuses the dexel stock on a plane)
  stock::PlacedStock p;
  p.force_inputs = forces;
  p.tool_frame = frame;
  p.tool = m.tool;
  p.law = m.law;
  p.spindle_speed = m.spindle_speed;
  p.size = *m.box;
  p.rotation = m.pose_rotation;
  p.origin = m.pose_origin;
  p.tool_axis = m.tool_axis;
  p.resolution = m.resolution;
  p.centre_cutting = m.centre_cutting;
  std::vector<int> descents;  // the program's lines that go down along the tool axis
  if (controller_) {  // the set point's motion down the workpiece's z (the program frame's): along the tool's axis
    const control::LineTrajectory traj = trajectory_;
    p.programmed_descent = [traj](double t) {
      const double elapsed = t - traj.start_time;
      if (elapsed < 0) return false;
      if (traj.toolpath) {
        const long i = traj.toolpath->segment_index(elapsed);
        if (i < 0) return false;
        // a descent, and the move after it: there the end teeth bear the axial lag the descent's thrust
        // left in the robot (without them the tip sank 0.3 mm into the helix's floor, docs/stock.md)
        const auto& segments = traj.toolpath->segments();
        const control::ToolpathSegment& g = segments[size_t(i)];
        if (elapsed > g.start_time + g.duration) return false;
        return g.to.z() < g.from.z() || (i > 0 && segments[size_t(i - 1)].to.z() < segments[size_t(i - 1)].from.z());
      }
      if (traj.duration > 0 && elapsed > traj.duration) return false;
      return (traj.frame_rotation.transpose() * traj.velocity).z() < 0;
    };
    p.nominal_axis = -(m.pose_rotation.transpose() * trajectory_.rotation * m.tool_axis);
    if (trajectory_.toolpath) {
      const auto& segments = trajectory_.toolpath->segments();
      for (size_t i = 0; i < segments.size(); ++i)
        if (segments[i].to.z() < segments[i].from.z() || (i > 0 && segments[i - 1].to.z() < segments[i - 1].from.z()))
          descents.push_back(segments[i].line);
    }
  }
  try {
    p.shape = stock::make_end_mill(m.shape, 0.5 * m.tool.diameter, m.corner_radius, m.flute_length);
    (void)stock::make_dexel_cutter(p.shape, p.tool, p.centre_cutting);  // what the cut on the stock models
  } catch (const UserError& e) {
    fail("milling.tool", std::string("[milling.tool] ") + e.what());
  }
  try {
    stock::DexelStock::check_size(p.size, p.resolution);
  } catch (const UserError& e) {
    fail("milling.resolution", std::string("[milling] ") + e.what());
  }
  MachiningScene scene;
  scene.tool_frame = m.tool_frame;
  scene.tool_axis = m.tool_axis;
  scene.tool_radius = p.shape.radius;
  scene.depth_limit = p.size.z();
  scene.axial_depth = m.axial_depth;
  scene.discs = 0;
  scene.box = true;
  scene.dexel = true;
  scene.size = p.size;
  scene.origin = p.origin;
  scene.rotation = p.rotation;
  scene_ = scene;
  workpiece_ = stock::make_placed_dexel_workpiece(model, p);
  try {
    workpiece_->start(0, q0, qd0);
  } catch (const UserError& e) {
    fail("milling.workpiece_pose", std::string("[milling] ") + e.what());
  }
  cut_models_ = dexel_cut_models(p, trajectory_, descents);
  std::fprintf(stderr, "note: %s\n", cut_models_.c_str());
}

std::vector<std::string> RobotMachining::column_names() const {
  std::vector<std::string> names;
  if (controller_) {
    for (const char* n : {"tcp_ref_x", "tcp_ref_y", "tcp_ref_z", "tcp_ref_rx", "tcp_ref_ry", "tcp_ref_rz"}) names.push_back(n);
    for (const std::string& j : joint_names_) names.push_back(j + "_ref");
    if (controller_->settings().force_filter_hz > 0)
      for (const char* n : {"sensed_Fx", "sensed_Fy", "sensed_Fz"}) names.push_back(n);
    if (controller_->settings().force_loop)
      for (const char* n : {"force_measured", "force_error", "force_shift"}) names.push_back(n);
    if (controller_->settings().deflection_compensation)
      for (const char* n : {"deflection_shift_x", "deflection_shift_y", "deflection_shift_z"}) names.push_back(n);
  }
  if (workpiece_)
    for (const char* n : {"cut_x", "cut_y", "chip_thickness_max"}) names.push_back(n);
  if (workpiece_ && workpiece_->spatial()) names.push_back("cut_z");
  if (workpiece_ && trajectory_.toolpath) names.push_back("contour_error");
  if (tool_modes_)
    for (const std::string& n : tool_modes_->column_names()) names.push_back(n);
  return names;
}

void RobotMachining::column_values(double t, std::vector<double>& v) const {
  v.clear();
  if (controller_) {
    Eigen::Vector3d p = trajectory_.position(t);  // the set point, with the force loop's shift
    if (const auto& loop = controller_->settings().force_loop) p += controller_->force_loop_state().shift * loop->direction;
    const Eigen::Vector3d r = control::rotation_vector(trajectory_.rotation);
    v.insert(v.end(), {p[0], p[1], p[2], r[0], r[1], r[2]});
    const Eigen::VectorXd& qr = controller_->joint_setpoint();
    for (int i = 0; i < qr.size(); ++i) v.push_back(qr[i]);
    if (const control::ForceSensor* sensor = controller_->force_sensor())
      v.insert(v.end(), {sensor->filtered().x(), sensor->filtered().y(), sensor->filtered().z()});
    if (controller_->settings().force_loop) {
      const control::ForceLoopState& f = controller_->force_loop_state();
      v.insert(v.end(), {f.measured, f.error, f.shift});
    }
    if (controller_->settings().deflection_compensation) {
      const Eigen::Vector3d& d = controller_->deflection_shift();  // taken off the set point, ground axes
      v.insert(v.end(), {d.x(), d.y(), d.z()});
    }
  }
  if (workpiece_) {
    const Eigen::Vector3d& c = workpiece_->accepted_centre();  // tool centre, workpiece coordinates
    v.insert(v.end(), {c.x(), c.y(), workpiece_->max_chip_thickness()});
    if (workpiece_->spatial()) v.push_back(c.z());  // tool tip above the top face (negative: cutting depth)
    // the tool centre's distance from the programmed path (the workpiece frame is the program's;
    // a planar workpiece's on XY), where the set point's lag is not an error
    if (trajectory_.toolpath)
      v.push_back(trajectory_.toolpath->distance(c, t - trajectory_.start_time, !workpiece_->spatial()));
  }
  if (tool_modes_) tool_modes_->column_values(v);
}

void RobotMachining::warn_short_moves(const control::Toolpath& tp, double acceleration) {
  // a feed move shorter than v^2/a peaks at sqrt(a L) (a triangle): it never cuts at its feed
  int told = 0;
  for (const control::ToolpathSegment& g : tp.segments()) {
    if (g.motion == 0 || g.reaches_feed()) continue;
    char text[400];
    std::snprintf(text, sizeof text,
                  "%s:%d: the G%d move of %.4g mm never reaches its feed F%.6g (%.4g mm/s): at %g m/s^2 it peaks at "
                  "sqrt(a L) = %.4g mm/s (the feed needs a move of v^2/a = %.4g mm)",
                  tp.file.c_str(), g.line, g.motion, g.length * 1e3, g.feed * 60000, g.feed * 1e3, acceleration,
                  g.peak_speed * 1e3, g.feed * g.feed / acceleration * 1e3);
    warnings_.push_back(text);
    if (++told <= 10) std::fprintf(stderr, "warning: %s\n", text);
  }
  if (told > 10) std::fprintf(stderr, "warning: %d more moves never reach their feed (summary.json lists them)\n", told - 10);
}

std::vector<std::pair<std::string, double>> RobotMachining::summary_values() const {
  std::vector<std::pair<std::string, double>> out;
  if (controller_) {
    out.emplace_back("controller_samples", double(controller_->samples()));
    if (controller_->settings().force_loop) out.emplace_back("force_setpoint_N", controller_->settings().force_loop->setpoint);
  }
  if (workpiece_) {
    out.emplace_back("removed_volume_m3", workpiece_->removed_volume());
    out.emplace_back("peak_cutting_force_N", recorder_->peak_force);
    // Chatter verdict (milling/chatter.hpp) on the tool point's advance per tooth period,
    // Y_k = X_k - X_k-1: the feed and any slow drift of the robot's servo loop cancel in the
    // differences the verdict takes of Y, a chatter vibration does not; the mean |Y| is the feed.
    const auto& X = recorder_->tool_point;
    if (X.size() >= 24) {
      std::vector<Eigen::Vector2d> Y;
      double feed = 0;
      for (size_t k = 1; k < X.size(); ++k) Y.push_back(X[k] - X[k - 1]), feed += Y.back().norm();
      milling::ChatterSettings cs;
      cs.feed_per_tooth = feed / double(Y.size());
      cs.min_window_growth = std::log(2.0);  // the controller's 100 Hz steps force the samples
      cs.saturation_horizon = 1;  // the chords' noise keeps the spring mode ringing (docs/stability.md)
      // the controller's held voltages repeat with the tooth period every q samples: judged on Y_k - Y_k-q
      if (controller_)
        cs.forced_period = milling::forced_period_samples(recorder_->tooth_period(), 1 / controller_->settings().sample_rate);
      const milling::ChatterVerdict v = milling::assess_chatter(Y, {}, {}, 0, cs);
      out.emplace_back("chatter", v.chatter ? 1.0 : 0.0);
      out.emplace_back("chatter_flip", v.chatter && v.kind == "flip" ? 1.0 : 0.0);
      out.emplace_back("chatter_multiplier", v.multiplier);
      out.emplace_back("chatter_metric", v.metric);
      out.emplace_back("chatter_samples", double(X.size()));
      out.emplace_back("chatter_confidence", v.confidence);
      out.emplace_back("chatter_forced_period", double(cs.forced_period));
    } else {  // no verdict (summary_texts: chatter_reason): the keys are there, null
      for (const char* k : {"chatter", "chatter_flip", "chatter_multiplier", "chatter_metric"})
        out.emplace_back(k, std::nan(""));
      out.emplace_back("chatter_samples", double(X.size()));
      out.emplace_back("chatter_confidence", std::nan(""));
    }
    out.emplace_back("failed_surface_updates", double(workpiece_->failed_updates()));
    if (recorder_->toolpath) {  // the contour error while cutting, on lines and on arcs (m)
      const char* kinds[2] = {"line", "arc"};
      for (int k = 0; k < 2; ++k) {
        const long n = recorder_->contour_steps[k];
        const std::string key = std::string("contour_error_") + kinds[k];
        out.emplace_back(key + "_rms_m", n > 0 ? std::sqrt(recorder_->contour_squares[k] / double(n)) : std::nan(""));
        out.emplace_back(key + "_max_m", n > 0 ? recorder_->contour_max[k] : std::nan(""));
        out.emplace_back(key + "_steps", double(n));
      }
    }
  }
  if (trajectory_.toolpath) {  // per move kind: the largest feed programmed and reached, m/s
    const auto& segments = trajectory_.toolpath->segments();
    out.emplace_back("program_time_s", trajectory_.toolpath->duration());
    for (int kind = 0; kind <= 3; ++kind) {
      double commanded = 0, reached = 0;
      int moves = 0, short_moves = 0;
      for (const control::ToolpathSegment& g : segments)
        if (g.motion == kind) {
          ++moves;
          commanded = std::max(commanded, g.feed), reached = std::max(reached, g.peak_speed);
          if (!g.reaches_feed()) ++short_moves;
        }
      if (moves == 0) continue;
      const std::string key = "feed_G" + std::to_string(kind);
      out.emplace_back(key + "_moves", double(moves));
      out.emplace_back(key + "_commanded_m_s", commanded);
      out.emplace_back(key + "_reached_m_s", reached);
      out.emplace_back(key + "_moves_below_feed", double(short_moves));
    }
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> RobotMachining::summary_texts() const {
  std::vector<std::pair<std::string, std::string>> out;
  if (workpiece_) {
    if (scene_->dexel) out.emplace_back("stock", "dexel");  // (layered runs' summaries as before)
    if (scene_->dexel) out.emplace_back("stock_cut_models", cut_models_);
    if (recorder_->tool_point.size() < 24)
      out.emplace_back("chatter_reason", "no verdict: the tool cut during " + std::to_string(recorder_->tool_point.size()) +
                                             " tooth periods, fewer than the 24 the verdict needs");
    if (!(workpiece_->removed_volume() > 0))
      out.emplace_back("cut_warning", "the run removed no material: the tool did not meet the workpiece before the run ended (check the "
                                      "workpiece's pose, the program's frame and its feeds, F in mm/min)");
  }
  if (!warnings_.empty()) {
    std::string all;
    for (const std::string& w : warnings_) all += (all.empty() ? "" : "; ") + w;
    out.emplace_back("toolpath_warnings", all);
  }
  return out;
}

void RobotMachining::Recorder::accept(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  peak_force = std::max(peak_force, workpiece_.accepted_force().norm());
  if (toolpath && workpiece_.max_chip_thickness() > 0) {
    const double elapsed = t - motion_start;
    const int arc = toolpath->segments()[size_t(toolpath->segment_index(elapsed))].arc ? 1 : 0;
    const double e = toolpath->distance(workpiece_.accepted_centre(), elapsed, in_plane);
    contour_squares[arc] += e * e;
    contour_max[arc] = std::max(contour_max[arc], e);
    ++contour_steps[arc];
  }
  if (!cutting_) {
    if (workpiece_.max_chip_thickness() <= 0) return;
    cutting_ = true;
    next_sample_ = t;
  }
  if (t < next_sample_ - 1e-6 * tooth_period_) return;
  if (workpiece_.spatial() || tip) {  // in the cutting plane; with tool modes the tip
    tool_point.push_back(workpiece_.accepted_centre().head<2>());
  } else {
    compute_output_poses(model_, data_, t, q, qd);
    tool_point.push_back(data_.output_position.col(frame_).head<2>());
  }
  next_sample_ += tooth_period_;
}

void RobotMachining::write_outputs(const std::string& out_dir) const {
  if (!workpiece_) return;
  if (!(workpiece_->removed_volume() > 0))
    std::fprintf(stderr, "warning: the run removed no material: the tool did not meet the workpiece before the run ended (check the "
                         "workpiece's pose, the program's frame and its feeds, F in mm/min)\n");
  workpiece_->write_outputs(out_dir);  // surface.csv, or stock.stl and stock_height.csv
  if (trajectory_.toolpath) write_toolpath_csv((std::filesystem::path(out_dir) / "toolpath.csv").string());
}

void RobotMachining::write_toolpath_csv(const std::string& path) const {
  // the programmed tool-centre path in the program (workpiece) frame, as surface.csv's
  // coordinates: every move sampled at most 0.1 mm apart, for the nominal outline of surface.png
  std::ofstream out(path + ".partial");
  out << "x_m,y_m,z_m,motion,line,tool_radius_m\n";
  char row[200];
  for (const control::ToolpathSegment& g : trajectory_.toolpath->segments()) {
    const int n = std::max(1, int(std::ceil(g.length / 1e-4)));
    for (int k = 0; k <= n; ++k) {
      const Eigen::Vector3d p = g.point(g.length * k / n);
      std::snprintf(row, sizeof row, "%.9g,%.9g,%.9g,%d,%d,%.9g\n", p.x(), p.y(), p.z(), g.motion, g.line, scene_->tool_radius);
      out << row;
    }
  }
  out.close();
  if (!out) throw UserError(path + ".partial: cannot write (disk full?)");
  std::filesystem::rename(path + ".partial", path);
}

}  // namespace robomill::machining
