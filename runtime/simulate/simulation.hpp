#pragma once
// Runs a case: integrates the model and writes DIR/timeseries.csv and DIR/summary.json.
#include <string>

#include "simulate/case_file.hpp"

namespace robomill {

struct SimulationSummary {
  std::string status;   // "complete" or "incomplete"
  std::string message;  // why it stopped early
  double end_time = 0;  // s, last accepted state
  long steps = 0;
  long iterations = 0;  // Newton iterations (fixed-step methods)
  double wall_seconds = 0;
  long rows = 0;
};

// `extra` inputs (a controller, the cutting process) are evaluated after the case's own inputs.
SimulationSummary run_simulation(const CaseSpec& spec, const Model& model, const std::string& out_dir,
                                 InputProvider* extra = nullptr);

}  // namespace robomill
