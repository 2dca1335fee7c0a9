#pragma once
// A time-domain milling run of a case file on its modal tool (`robomill mill`, `robomill.mill`),
// written to a run directory: timeseries.csv (every step), surface.csv (the machined surface) and
// summary.json (the chatter verdict; written last, so a directory with it is whole).
#include <atomic>
#include <string>

namespace robomill::milling {

struct MillRunStatus {
  std::string status;   // complete, incomplete (the integrator gave up) or interrupted (`stop` was set)
  std::string message;  // what stopped an incomplete run
  std::string verdict, kind;  // chatter or stable; stable, hopf or flip
  double metric = 0;
  double end_time = 0;  // s, the last row's time
};

// Reads and checks the case (UserError, exit 2, with FILE:LINE), then prepares `out` (refusing a
// previous run's directory with no_clobber) and runs. Every row is kept whatever the status; a
// run refused before its first row leaves no directory behind.
MillRunStatus mill_case_file(const std::string& case_file, const std::string& out, bool no_clobber,
                             const std::atomic<bool>* stop);

}  // namespace robomill::milling
