#pragma once
// A run as a 3-D replay: RUN_DIR/replay.html, one offline page (three.js inlined) that plays the
// frames simulate recorded (frames.csv, frames.json), the tool and the workpiece (scene.json), the
// machined surface (surface.csv), the set point and the tool point's trace (timeseries.csv).
#include <string>

#include "machining/robot_machining.hpp"

namespace robomill::replay {

struct ReplaySettings {
  std::string out;               // the page; empty: RUN_DIR/replay.html
  int max_samples = 3000;        // longer runs are decimated to at most this many poses
  double deformation_scale = 1;  // the page's initial beam deformation scale
};

// RUN_DIR/scene.json: the tool and the workpiece of a milling run, for the replay.
void write_scene_json(const std::string& run_dir, const machining::MachiningScene& scene);

// Writes the page; returns its path. Throws UserError (exit 2) naming what is missing or wrong in
// RUN_DIR, and (exit 1) when three.js is not installed.
std::string write_replay(const std::string& run_dir, const ReplaySettings& settings = {});

// Where three.js is read from: $ROBOMILL_THREE_DIR, else the build's (Debian's libjs-three).
std::string three_js_directory();

}  // namespace robomill::replay
