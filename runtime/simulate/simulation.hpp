#pragma once
// Runs a case: integrates the model and writes DIR/timeseries.csv and DIR/summary.json.
#include <atomic>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "simulate/case_file.hpp"

namespace robomill {

struct SimulationSummary {
  // "complete", "incomplete" (the integrator failed), "timeout" (RunLimits::wall_seconds) or
  // "interrupted" (RunLimits::stop)
  std::string status;
  std::string message;  // why it stopped early
  double end_time = 0;  // s, last accepted state
  long steps = 0;
  long iterations = 0;  // Newton iterations (fixed-step methods)
  double wall_seconds = 0;
  long rows = 0;
};

// What a controller or a cutting process adds to the output: columns of timeseries.csv (sampled
// with each row, after the accepted step) and numbers in summary.json.
class OutputColumns {
 public:
  virtual ~OutputColumns() = default;
  virtual std::vector<std::string> column_names() const = 0;
  virtual void column_values(double t, std::vector<double>& values) const = 0;
  virtual std::vector<std::pair<std::string, double>> summary_values() const { return {}; }
  virtual std::vector<std::pair<std::string, std::string>> summary_texts() const { return {}; }  // reasons, warnings
};

// When a run stops before its duration, checked after every accepted step (fixed-step methods)
// or every output row and input event (CVODE).
struct RunLimits {
  double wall_seconds = 0;                  // > 0: a run longer than this stops as "timeout"
  const std::atomic<bool>* stop = nullptr;  // set: the run stops as "interrupted"
  std::function<void(double t)> progress;   // told the simulated time after each output row
};

// `extra` inputs (a controller, the cutting process) are evaluated after the case's own inputs.
// summary.json also records `case_hash`, the sha256 of the case file, by which a resumed sweep
// knows a run it already has.
SimulationSummary run_simulation(const CaseSpec& spec, const Model& model, const std::string& out_dir,
                                 InputProvider* extra = nullptr,
                                 const OutputColumns* columns = nullptr, const RunLimits& limits = {});

// DIR/frames.json: the model's frames (name, parent, rest_length) as frames.csv (or frames.bin)
// lists them.
void write_frames_json(const std::string& out_dir, const Model& model, bool binary);

// sha256 of a file's bytes ("" when it cannot be read)
std::string file_sha256(const std::string& path);

}  // namespace robomill
