#pragma once
// A time-domain milling run on the modal tool model (Eq. 3) with the generalized-alpha integrator:
// the machine axes follow the nominal path, the tool deflects under the cutting force, the surface
// is updated after each accepted step.
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "milling/chatter.hpp"
#include "milling/forces.hpp"
#include "milling/lobes.hpp"
#include "milling/path.hpp"
#include "milling/process.hpp"
#include "milling/surface.hpp"
#include "stock/workpiece.hpp"

namespace robomill::milling {

// A tool's shape for the dexel stock ([tool] shape keys, docs/milling.md).
struct ToolShape {
  stock::EndShape shape = stock::EndShape::flat;
  double corner_radius = 0;  // m, a bull nose's (a ball's is its radius)
  double flute_length = 0;   // m, 0: not given
  bool centre_cutting = true;
  int line = 0;              // the line of the first shape key given (0: none given)
};

struct MillingScenario {
  ModalDynamics modes;
  ToolGeometry tool;
  double axial_depth = 0;          // m
  double max_disc_thickness = 0;   // m
  CuttingLaw law;
  double spindle_speed = 0;        // rad/s
  ToolPath path;
  std::vector<Eigen::Vector2d> workpiece;              // polygon
  std::vector<std::vector<Eigen::Vector2d>> precut;    // convex regions already machined
  double duration = 0;             // s
  int steps_per_tooth_period = 0;  // time step = tooth period / this
  double rho_infinity = 1.0;
  double cell_size = 0;            // m, 0: a quarter of the tool radius
  ProcessSettings process;
  // The workpiece model: the layered surface (default) or the dexel stock of this resolution (m)
  bool dexel = false;
  double resolution = 0;
  // The dexel stock's tool: its shape and its axis against the feed (lead, tilt, rad)
  ToolShape shape;
  double lead = 0, tilt = 0;
};

struct MillingResult {
  std::vector<double> t;
  std::vector<Eigen::Vector2d> deflection;  // tool deflection (model output), m
  std::vector<Eigen::Vector3d> centre;      // tool centre, m
  std::vector<Eigen::Vector3d> force;       // force on the tool, N
  std::vector<Eigen::Vector2d> samples;     // deflection once per tooth period
  ChatterVerdict verdict;
  // The modal tool the run integrated; kept (and declared first, so destroyed last) because the
  // workpiece holds a reference to it.
  std::unique_ptr<Model> model;
  std::unique_ptr<stock::Workpiece> workpiece;  // what was cut (stock/workpiece.hpp)
  int steps_per_tooth_period = 0;
  double step = 0;
  long failed_erasures = 0;
  std::string integration_failure;  // empty unless the integrator gave up (verdict: chatter) or the cut was refused
  bool refused = false;             // the workpiece refused the cut (stock::CutRefused): not chatter
  bool interrupted = false;         // `stop` was set: the run ended after its current step
};

// Steps per tooth period: at least the paper's 30 per revolution and `steps_per_mode_period` per
// period of the fastest mode.
int steps_per_tooth_period(const ModalDynamics& modes, int teeth, double spindle_speed,
                           int steps_per_revolution, int steps_per_mode_period);

// Runs the scenario; `record` keeps the time series (samples and verdict are always computed).
// `stop` (may be null), once set, ends the run after its current step.
MillingResult run_milling(const MillingScenario& scenario, bool record,
                          const ChatterSettings& chatter = {}, const std::atomic<bool>* stop = nullptr);

}  // namespace robomill::milling
