#pragma once
// Stability lobes of a robot milling case (`robomill stability`, `robomill.stability`): the closed
// loop linearized at the case's initial pose or at poses along its path (robot_stability.hpp), and
// at each pose the critical depth per spindle speed by semi- or full discretization, the first
// crossing of |mu| = 1 from depth 0 refined by bisection.
#include <string>
#include <vector>

#include "machining/robot_stability.hpp"
#include "milling/lobes.hpp"

namespace robomill::machining {

struct LobeBoundary {
  double depth = 0;           // m; depth_max when the cut is stable up to it
  std::string kind = "none";  // hopf, flip; none: stable up to depth_max
};

// The first crossing of |mu| = 1 on `steps` depths from 0 to depth_max, refined by bisection to
// 1e-4 depth_max: a lobe that closes again above (an island) does not hide the lower boundary.
LobeBoundary lobe_boundary(milling::DelayMapStability& ws, double depth_max, int steps);

struct RobotLobesSettings {
  std::vector<double> spindle_speed_rpm;
  double depth_max = 0;  // m
  std::string method = "sdm";  // sdm or fdm
  LoopSettings loop;
  int along_path = 0;    // poses along the path (0: the initial pose)
  int intervals = 40;    // discretization intervals per tooth period
  int depth_steps = 25;  // depths scanned before the bisection
  int threads = 2;       // over the speeds
  double at_rpm = 0;     // the one speed of `at_speed` (0: the case's)
};

// How the caller names the settings, for the messages (the CLI's flags, Python's arguments).
struct RobotLobesNames {
  std::string depth_max = "depth_max", method = "method", along_path = "along_path", intervals = "intervals",
              depth_steps = "depth_steps", at_rpm = "at_rpm", speeds = "speeds_rpm", threads = "threads";
};
// UserError (exit 2) for a value out of its range, before anything is read or computed.
void check_robot_lobes_settings(const RobotLobesSettings& s, const RobotLobesNames& names = {});

struct RobotLobes {
  std::vector<StabilityPose> poses;
  std::vector<std::vector<LobeBoundary>> lobes;  // per pose, per speed (empty: the pose does not cut)
  std::vector<LobeBoundary> at_speed;            // per pose, at chosen_rpm (kind "no_cut" when it does not cut)
  double chosen_rpm = 0;
  int cutting_poses = 0;
  int dropped_states = 0;  // the most states of a pose the cut neither reaches nor sees
  double dropped_growth = 0;  // the fastest growth among them, 1/s (-inf: none grows)
  double model_seconds = 0, linearization_seconds = 0, lobe_seconds = 0, lobe_cpu_seconds = 0;
};

// Reads and checks the case (UserError FILE:LINE), loads its model, linearizes and computes.
RobotLobes robot_lobes(const std::string& case_file, const RobotLobesSettings& settings);

}  // namespace robomill::machining
