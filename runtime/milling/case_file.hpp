#pragma once
// Milling case files (TOML, SI units; spindle speed in rpm at this edge only). See docs/milling.md.
#include <optional>
#include <string>
#include <toml++/toml.h>

#include "milling/lobes.hpp"
#include "milling/lobes_time_domain.hpp"
#include "milling/simulation.hpp"

namespace robomill::milling {

// The fastest spindles (air-bearing, for micro-milling) turn at a few 1e5 rpm; a spindle speed
// above 1e6 rpm is a unit mistake (rad/s or Hz written as rpm would be lower, not higher), and it
// would make the steps of a revolution too short to count.
constexpr double max_spindle_speed_rpm = 1e6;
inline const char* const spindle_speed_too_high = "'spindle_speed_rpm' is more than 1e6 rpm (the fastest spindles turn at a few 1e5 rpm)";
// Below 1 rpm a tool does not mill (it turns once a minute); a tool at rest is a drill's feed.
constexpr double min_spindle_speed_rpm = 1;
inline const char* const spindle_speed_too_low = "'spindle_speed_rpm' is less than 1 rpm (a milling spindle turns at 100s to 10000s)";
// The surface is swept in angle steps of at most this (rad) per integration step: below 1e-6 rad
// (0.2 arc seconds; the seed's 0.0044 rad) a step's sweep would take 1e5 pieces or more.
constexpr double min_surface_angle_step = 1e-6;
inline const char* const surface_angle_step_too_small = "'surface_angle_step' is less than 1e-6 rad (the seed's is 0.0044 rad)";
// Above 10 degrees a chord of the tooth tip's arc sags by R (1 - cos 5 deg), 0.4 % of the radius:
// 20 um on a 10 mm tool, several feeds per tooth: the surface would no longer carry the chip.
constexpr double max_surface_angle_step = M_PI / 18;
inline const char* const surface_angle_step_too_large =
    "'surface_angle_step' is more than 0.1745 rad (10 deg): its chords sag by 0.4 % of the tool radius, more than a "
    "feed per tooth (the seed's is 0.0044 rad)";

struct MillingCase {
  std::string file;
  ModalDynamics modes;
  std::vector<int> mode_lines;  // the line of each of modes.directed
  ToolGeometry tool;
  CuttingLaw law;
  // straight cut ([cut])
  bool has_cut = false;
  double radial_depth = 0;
  bool up_milling = false;
  double feed_per_tooth = 0;
  double axial_depth = 0;
  double max_disc_thickness = 0;
  double spindle_speed = 0;  // rad/s
  // general path ([path] and [workpiece])
  bool has_path = false;
  ToolPath path;
  std::vector<Eigen::Vector2d> workpiece;
  bool dexel = false;      // [workpiece] stock = "dexel" (docs/stock.md)
  double resolution = 0;   // m, the dexel stock's cells
  ToolShape shape;         // [tool] shape, corner_radius, flute_length, centre_cutting
  double lead = 0, tilt = 0;  // rad, [path] lead_deg, tilt_deg: the tool axis against the feed
  double duration = 0;  // s, 0: the path's own duration
  // numerics
  int tooth_periods = 80;
  int steps_per_revolution = 30;
  int steps_per_mode_period = 32;
  double rho_infinity = 1.0;
  double surface_angle_step = M_PI / 180;
  int sdm_intervals = 40;
  int length_line = 1;  // the line that sets the run's length ([simulation] duration, tooth_periods, [path])
  int workpiece_line = 1;  // [workpiece]'s (a straight cut's workpiece follows from the run's length)
};

// The most integration steps a `mill` run may take (it keeps a row of every step): 1e9, checked
// by mill_scenario before anything is allocated.
constexpr double max_milling_steps = 1e9;

// Throws UserError "FILE:LINE: what is wrong".
MillingCase read_milling_case(const std::string& path);

// A [dynamics] table (`x`, `y`, `modes`; `where` names it in messages), also read as a robot
// case's [milling.tool_modes]. Residue modes become real modes (mode_from_residue) or are refused.
// `lines` (may be null) gets the line of each directed mode.
ModalDynamics read_dynamics_table(const std::string& file, const toml::table& dynamics, const std::string& where,
                                  std::vector<int>* lines = nullptr);
// UserError "FILE:LINE: ..." for a residue mode further than max_residue_phase_error from a real
// mode, which `what` (a method: "SDM", "the time domain") cannot represent.
void check_real_modes(const std::string& file, const ModalDynamics& modes, const std::vector<int>& lines,
                      const std::string& what);
// The [tool] and [cutting] tables, also read by robot machining cases. With `shape_keys`, [tool]
// may hold the keys read_tool_shape reads (the dexel stock's tools).
ToolGeometry read_tool_table(const std::string& file, const toml::table& tool, bool shape_keys = false);
// The tool's shape keys of a [tool] table (docs/milling.md): shape = "flat" | "ball" | "bull",
// corner_radius (m, bull: 0 < r_c < R), flute_length (m, > 0), centre_cutting (flat and bull;
// a ball's is true). `diameter` as read_tool_table read it. FILE:LINE errors for bad values.
ToolShape read_tool_shape(const std::string& file, const toml::table& tool, double diameter);
CuttingLaw read_cutting_table(const std::string& file, const toml::table& cutting);

StabilityProblem stability_problem(const MillingCase& c);
StraightCut straight_cut(const MillingCase& c);
TimeDomainSettings time_domain_settings(const MillingCase& c);
// The scenario `robomill mill` runs: the [path] over the [workpiece] if given, else the [cut].
MillingScenario mill_scenario(const MillingCase& c);

}  // namespace robomill::milling
