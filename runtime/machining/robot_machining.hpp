#pragma once
// A robot simulation case with the seed's controller and milling (Sections II.C, III.D, IV): the
// [controller], [trajectory] and [milling] tables of a simulation case file (docs/case-file.md).
// The controller drives the motor voltages, the cutting process puts the milling force on the
// tool point; both act only on accepted steps.
#include <algorithm>
#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/joint_controller.hpp"
#include "machining/tool_modes.hpp"
#include "milling/lobes.hpp"
#include "milling/process.hpp"
#include "simulate/case_file.hpp"
#include "simulate/simulation.hpp"
#include "stock/end_mill.hpp"
#include "stock/workpiece.hpp"

namespace robomill::machining {

struct ControllerSpec {
  std::vector<std::string> joints, actuators, feedback;  // coordinate / input names, one per joint
  std::vector<control::PidGains> gains;
  double sample_rate = 100, start_time = 0.05;
  control::IkMethod ik = control::IkMethod::numerical;
  std::optional<std::array<double, 3>> link_lengths;  // planar3r; default: the model's L1, L2, L3
  std::vector<std::string> task;                      // numerical IK rows; empty: from the model
  std::string tool_frame;                             // empty: [milling] tool_frame, else "tcp"
  control::NumericalIkSettings numerical;             // tolerances
  bool gravity_compensation = false;
  control::FeedforwardKind feedforward = control::FeedforwardKind::none;
  bool deflection_compensation = false;
  control::DeflectionForce deflection_force = control::DeflectionForce::sensed;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // [trajectory], m/s, ground axes
  double motion_duration = 0;                          // s, 0: unbounded
  std::optional<double> motion_start;                  // s, [trajectory] start_time (default: the controller's)
  std::string toolpath;                                // [trajectory] G-code file, absolute path
  control::ToolpathLimits toolpath_limits;
  std::optional<double> toolpath_spindle_rpm;          // the program's S word
  // force_compensation = { filter_hz, gain }, force = { direction, setpoint, kp, ki, ... }
  double force_filter_hz = 0;
  std::optional<control::ForceCompensationSettings> force_compensation;
  std::optional<control::ForceLoopSettings> force_loop;
};

struct MillingSpec {
  std::string tool_frame = "tcp";
  std::array<std::string, 3> forces{"Fx", "Fy", "Fz"};
  milling::ToolGeometry tool;
  milling::CuttingLaw law;
  double spindle_speed = 0;  // rad/s
  double axial_depth = 0, max_disc_thickness = 0;  // m
  std::vector<Eigen::Vector2d> workpiece;  // polygon in workpiece coordinates, m
  Eigen::Vector2d workpiece_origin = Eigen::Vector2d::Zero();  // planar: its (0, 0) in the base frame, m
  // In space: a box [0, lx] x [-ly, 0] x [-lz, 0] in the workpiece frame (top face z = 0), placed by
  // workpiece_pose; the tool axis, the modelled depth and the 2.5-D limits.
  std::optional<Eigen::Vector3d> box;                  // lx, ly, lz, m
  Eigen::Vector3d pose_origin = Eigen::Vector3d::Zero();
  Eigen::Matrix3d pose_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d tool_axis = Eigen::Vector3d::UnitZ();  // tool frame axis, spindle to tip
  double max_depth = 0;          // m, 0: twice (axial depth + depth tolerance), at most lz
  double depth_tolerance = 0;    // m, how far the end may reach into uncut material (set when read)
  double max_tilt = 0;           // rad (set when read: at most the 2.5-D surface's bound)
  double plunge_tolerance = 0;   // m per accepted step, 0: a tenth of a disc
  double surface_angle_step = M_PI / 180;
  int steps_per_revolution = 0;  // > 0: the integrator step follows the spindle speed
  // [milling.tool_modes]: spindle and tool modes in series at the tool point (directions in ground
  // axes): the tip deflects by the robot's tool-point deflection plus theirs under the same force.
  milling::ModalDynamics tool_modes;
  std::vector<int> tool_mode_lines;
  // [milling] stock = "dexel" (docs/stock.md): the tri-dexel stock of the box at `resolution` (m)
  // instead of the layered surface; the tool's solid from [milling.tool] shape, corner_radius,
  // flute_length, centre_cutting (milling/case_file.hpp read_tool_shape).
  bool dexel = false;
  double resolution = 0;  // m
  stock::EndShape shape = stock::EndShape::flat;
  double corner_radius = 0, flute_length = 0;  // m
  bool centre_cutting = true;  // [milling.tool] centre_cutting: the end teeth reach the axis
};

struct MachiningSpec {
  std::string file;
  std::optional<ControllerSpec> controller;
  std::optional<MillingSpec> milling;
  std::map<std::string, int> lines;  // "controller.joints", "milling" (the table) -> line
  bool empty() const { return !controller && !milling; }
  // "FILE:LINE" of a key, else of its table, for the names checked against the model later
  std::string where(const std::string& key) const;
};

// What a replay of the run draws of the cut (runtime/replay): the tool and the workpiece.
struct MachiningScene {
  std::string tool_frame;
  Eigen::Vector3d tool_axis = Eigen::Vector3d::UnitZ();  // tool frame axes, spindle to tip
  double tool_radius = 0, depth_limit = 0, axial_depth = 0;  // m; the discs span depth_limit
  int discs = 0;
  bool dexel = false;  // the dexel stock (stock.stl, stock_height.csv) instead of the layered surface
  bool box = false;  // in space: [0, lx] x [-ly, 0] x [-lz, 0]; planar: [0, lx] x [-ly, 0] at z = 0
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // lx, ly, lz (planar: lz = 0), m
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // workpiece frame in ground
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

// Reads the [controller], [trajectory] and [milling] tables of a case file (FILE:LINE errors).
MachiningSpec read_machining(const std::string& path);

// An omitted `duration` of a G-code case is the program's end plus this settling time (s).
constexpr double toolpath_settling_time = 0.2;
// A milling G-code move whose feed per tooth is outside this (m) is refused; below
// min_warned_feed_per_tooth it is warned (docs/case-file.md says why).
constexpr double min_feed_per_tooth = 1e-7, min_warned_feed_per_tooth = 1e-6;

// The force sensor's cut-off of `deflection_compensation = true` without a force table (Hz): the
// mean cutting force passes, the tooth-frequency ripple (hundreds of Hz) mostly does not.
constexpr double default_deflection_filter_hz = 100;

// The highest controller sample rate a case may ask for (Hz; robot_machining.cpp says why).
constexpr double max_sample_rate = 1e6;

// What the machining tables change in the rest of the case: with [milling] steps_per_revolution
// the integrator step is one revolution divided by it (so a sweep over spindle speeds keeps the
// same resolution per revolution). With a G-code toolpath (the model is loaded to know where the
// tool starts) a `duration` that ends before the program is refused, an omitted one is the
// program's end plus toolpath_settling_time. Then the run's rows, steps and controller samples
// are bounded (max_integration_steps), once every value is final; throws UserError(FILE:LINE).
// First, with [initial] equilibrium = true, the static pose and its holding inputs become the
// case's initial state (case_spec.initial, case_spec.equilibrium_inputs; control/equilibrium.hpp).
void apply_to_case(const MachiningSpec& spec, CaseSpec& case_spec);

// The set point's start (the tool frame at the initial state) in the program frame (m), and the
// time the program's motion starts (s).
Eigen::Vector3d program_start(const MachiningSpec& spec, const CaseSpec& case_spec, const Model& model);
double motion_start_time(const ControllerSpec& c);

// The providers and output columns of one run. Checks every name against the model and the
// integrator against the 30-steps-per-revolution rule before anything runs.
// `linearized`: checked for `robomill stability` (the tool modes are not set up for a run then).
class RobotMachining : public OutputColumns {
 public:
  RobotMachining(const MachiningSpec& spec, const CaseSpec& case_spec, const Model& model, bool linearized = false);
  InputProvider* inputs() { return &stack_; }

  std::vector<std::string> column_names() const override;
  void column_values(double t, std::vector<double>& values) const override;
  std::vector<std::pair<std::string, double>> summary_values() const override;
  std::vector<std::pair<std::string, std::string>> summary_texts() const override;
  // The program's warnings (feeds the profile never reaches, feeds per tooth below a micrometre),
  // told on stderr when the job is made.
  const std::vector<std::string>& warnings() const { return warnings_; }

  // surface.csv (workpiece coordinates) when milling on the layered surface, stock.stl and
  // stock_height.csv on the dexel stock, and toolpath.csv (the programmed path in
  // the same coordinates) for a G-code case; nothing otherwise. Call after the run, also after a
  // failed one: it holds what was cut.
  void write_outputs(const std::string& out_dir) const;
  const milling::Surface* surface() const { return surface_; }  // the layered surface, else null
  const stock::Workpiece* workpiece() const { return workpiece_.get(); }
  const control::JointController* controller() const { return controller_.get(); }
  const std::optional<MachiningScene>& scene() const { return scene_; }

 private:
  InputStack stack_;
  std::unique_ptr<control::JointController> controller_;
  std::vector<std::string> joint_names_;
  std::vector<int> task_;
  control::LineTrajectory trajectory_;
  std::optional<MachiningScene> scene_;  // when milling
  std::unique_ptr<stock::Workpiece> workpiece_;  // what the tool cuts, when milling
  const milling::Surface* surface_ = nullptr;    // the layered one's surface (owned by workpiece_)
  std::unique_ptr<SeriesToolModes> tool_modes_;  // [milling.tool_modes], in series at the tool point
  std::vector<std::string> warnings_;
  std::string cut_models_;  // the dexel stock's cut: which lines take which model (said once)
  // The layered surface, its process placed on the box or checked on the plane (FILE:LINE refusals).
  void make_layered(const MachiningSpec& spec, const Model& model, int frame, const std::array<int, 3>& forces,
                    const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0);
  // The dexel stock of the box.
  void make_dexel(const MachiningSpec& spec, const Model& model, int frame, const std::array<int, 3>& forces,
                  const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0);
  void write_toolpath_csv(const std::string& path) const;
  void warn_short_moves(const control::Toolpath& toolpath, double acceleration);
  // After each accepted step: the largest cutting force (rows may miss the peaks) and, once per
  // tooth period from the first contact on, the tool point for the chatter verdict.
  class Recorder : public InputProvider {
   public:
    Recorder(const Model& model, int frame, const stock::Workpiece& workpiece, double tooth_period)
        : model_(model), data_(model), frame_(frame), workpiece_(workpiece), tooth_period_(tooth_period) {}
    void evaluate(double, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd&) override {}
    void accept(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) override;
    double peak_force = 0;
    std::vector<Eigen::Vector2d> tool_point;  // once per tooth period while cutting, m
    // G-code cases: the contour error at every accepted step while the tool cuts, by the kind of
    // the move the set point is on (lines: G0/G1, arcs: G2/G3): sums of squares, maxima, steps
    const control::Toolpath* toolpath = nullptr;
    double motion_start = 0;
    bool in_plane = false;
    bool tip = false;  // sample the tip (the process's centre, with the tool modes), not the frame
    std::array<double, 2> contour_squares{0, 0}, contour_max{0, 0};
    std::array<long, 2> contour_steps{0, 0};
    double tooth_period() const { return tooth_period_; }

   private:
    const Model& model_;
    Data data_;
    int frame_;
    const stock::Workpiece& workpiece_;
    double tooth_period_, next_sample_ = 0;
    bool cutting_ = false;
  };
  std::unique_ptr<Recorder> recorder_;
};

}  // namespace robomill::machining
