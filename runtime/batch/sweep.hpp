#pragma once
// Batch runs: a simulation case run over a grid of values of some of its keys (axial depth and
// spindle speed for a stability chart, spring stiffness, gains), in parallel threads, MPI ranks
// or shards of a job array, one row per run in sweep.csv. Each run is an ordinary
// `robomill simulate` of a case file written into its own directory, so any run can be repeated
// alone. A sweep is resumable: OUT/sweep.json records its definition and each run's case hash,
// and a run whose directory holds a summary with that hash is not run again.
#include <string>
#include <vector>

namespace robomill::batch {

// One varied key: a dotted TOML path in the case ("milling.axial_depth", "parameters.Kr") and
// its values.
struct Axis {
  std::string key;
  std::vector<double> values;
};

// "KEY=FIRST:LAST:COUNT" (linear), "KEY=FIRST:LAST:COUNT:log" (geometric, FIRST and LAST > 0) or
// "KEY=V1,V2,V3" (a list). Throws UserError.
Axis parse_axis(const std::string& text);

struct SweepSettings {
  int threads = 2;
  bool summary_only = false;  // one row per run in timeseries.csv at the end, no surface picture
  bool resume = false;        // OUT must hold this sweep already
  bool fresh = false;         // start over: OUT's runs, sweep.json and sweep.csv are removed first
  double run_timeout = 0;     // s of wall time per run, 0: none
  int shard_index = 0, shard_count = 1;  // this process runs the runs r with r % count == index
  bool quiet = false;                    // no progress line
};

struct SweepResult {
  int runs = 0;         // in the sweep
  int kept = 0;         // found done in OUT
  int ran = 0;          // run by this call (this process, or every rank under MPI)
  int complete = 0, failed = 0, not_run = 0;  // over the sweep (failed: incomplete, timeout, error)
  int interrupted_runs = 0;  // over the sweep: stopped by a signal at their current step, rows kept
  bool interrupted = false;  // a signal stopped it
  bool wrote_csv = false;    // false for a shard and for MPI ranks other than 0
  int ranks = 1, rank = 0;  // MPI processes (1 without MPI) and this one's rank
  double mpi_wait_per_run = 0;  // s a rank waited for a run id from rank 0, on the mean (rank 0)
  double wall_seconds = 0;
  double cpu_seconds = 0;  // user + system time of this process over the sweep (all its threads)
};

// Writes OUT/sweep.json, OUT/runs/NNNN/{case.toml, timeseries.csv, summary.json, surface.csv},
// OUT/sweep.csv (run, the axes' values, status, end_time_s, wall_time_s, the numbers of
// summary.json, message) and OUT/summary.json (the sweep's status: complete, incomplete or
// interrupted, and its counts). Every grid point is checked (key exists, value accepted) before
// any run starts. Run under mpirun, rank 0 hands the runs out and writes sweep.csv. On a stop
// signal (stop_requested()) no run is started, the runs in flight end at their current step as
// "interrupted" (their rows kept), and sweep.csv and summary.json say so.
SweepResult run_sweep(const std::string& case_file, const std::vector<Axis>& axes,
                      const std::string& out_dir, const SweepSettings& settings);

// OUT/sweep.csv from OUT/sweep.json and the runs' summaries (after the shards of a job array).
SweepResult collect_sweep(const std::string& out_dir);

// "I/N" -> index I (0 <= I < N) and count N. Throws UserError.
void parse_shard(const std::string& text, int& index, int& count);

}  // namespace robomill::batch
