// sweep CASE.toml --vary KEY=... [...] [--threads N] [--summary-only] [--out DIR] [--resume]
//       [--fresh] [--run-timeout S] [--shard I/N] [--quiet]
// sweep --collect DIR
#include <cstdio>
#include <memory>
#include <thread>

#include "batch/sweep.hpp"
#include "cli/verbs.hpp"
#include "core/error.hpp"
#include "core/stop.hpp"

namespace robomill::cli {

void add_batch_verbs(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "sweep", "Run a simulation case over a grid of values of its keys, in parallel: DIR/sweep.csv and DIR/runs/");
  struct Options {
    std::string file, out = "results/sweep", shard, collect;
    std::vector<std::string> vary;
    int threads = 0;  // 0: not given (the machine's cores)
    double run_timeout = 0;
    bool summary_only = false, resume = false, fresh = false, quiet = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("case", o->file, "case file (TOML)");
  cmd->add_option("--vary", o->vary,
                  "KEY=FIRST:LAST:COUNT, KEY=FIRST:LAST:COUNT:log or KEY=V1,V2,..., a dotted key of the case "
                  "(milling.axial_depth, parameters.Kr, milling.spindle_speed_rpm); several make a grid");
  cmd->add_option("--threads", o->threads, "parallel runs (default: the machine's cores; one per rank under MPI)");
  cmd->add_flag("--summary-only", o->summary_only, "keep only the first and last row of each run's timeseries");
  cmd->add_option("--out", o->out, "output directory (default: results/sweep)");
  cmd->add_flag("--resume", o->resume,
                "go on with the sweep in DIR (the same command without it does the same; this one refuses a DIR "
                "without a sweep)");
  cmd->add_flag("--fresh", o->fresh, "start over: remove DIR's runs, sweep.json and sweep.csv first");
  cmd->add_option("--run-timeout", o->run_timeout, "seconds of wall time a run may take; a longer one is 'timeout'");
  cmd->add_option("--shard", o->shard,
                  "I/N: run only the runs r with r % N == I (a job array); then `sweep --collect DIR` writes sweep.csv");
  cmd->add_option("--collect", o->collect, "write DIR/sweep.csv from DIR's runs (after the shards), run nothing");
  cmd->add_flag("--quiet", o->quiet, "no progress line on stderr");
  cmd->callback([o, cmd] {
    if (!o->collect.empty()) {
      if (!o->file.empty() || !o->vary.empty() || !o->shard.empty())
        throw UserError("--collect DIR takes no case, --vary or --shard: it reads DIR/sweep.json");
      const batch::SweepResult r = batch::collect_sweep(o->collect);
      std::printf("%d runs: %d complete, %d failed, %d interrupted, %d not run; wrote %s/sweep.csv\n", r.runs,
                  r.complete, r.failed, r.interrupted_runs, r.not_run, o->collect.c_str());
      if (r.complete < r.runs) throw UserError("some runs did not complete (see sweep.csv)", 3);
      return;
    }
    if (o->file.empty()) throw UserError("sweep: give a case file (or --collect DIR)");
    if (cmd->count("--threads") && (o->threads < 1 || o->threads > 1024))
      throw UserError("--threads must be between 1 and 1024 parallel runs");
    if (o->out.empty()) throw UserError("--out: the output directory's name is empty");
    if (o->vary.empty()) throw UserError("sweep: give at least one --vary KEY=FIRST:LAST:COUNT");
    std::vector<batch::Axis> axes;
    for (const auto& v : o->vary) axes.push_back(batch::parse_axis(v));
    batch::SweepSettings s;
    s.threads = o->threads > 0 ? o->threads : int(std::max(1u, std::thread::hardware_concurrency()));
    s.summary_only = o->summary_only;
    s.resume = o->resume;
    s.fresh = o->fresh;
    s.run_timeout = o->run_timeout;
    s.quiet = o->quiet;
    if (!o->shard.empty()) batch::parse_shard(o->shard, s.shard_index, s.shard_count);
    // Ctrl-C, SIGTERM: no run starts, the runs in flight end at their current step ("interrupted",
    // rows kept), sweep.csv and summary.json are written, exit 130
    install_stop_handlers();
    const batch::SweepResult r = batch::run_sweep(o->file, axes, o->out, s);
    if (r.rank != 0) return;  // rank 0 reports
    const std::string where = r.ranks > 1 ? std::to_string(r.ranks) + " MPI ranks" : std::to_string(s.threads) + " threads";
    std::printf("%d runs (%d complete, %d failed, %d interrupted, %d not run; %d kept from before, %d run now) on %s "
                "in %.2f s (CPU %.2f s%s)",
                r.runs, r.complete, r.failed, r.interrupted_runs, r.not_run, r.kept, r.ran, where.c_str(),
                r.wall_seconds, r.cpu_seconds, r.ranks > 1 ? " on rank 0" : "");
    if (r.ranks > 1) std::printf("; a rank waited %.3f ms for each run id", 1e3 * r.mpi_wait_per_run);
    if (r.wrote_csv)
      std::printf("; wrote %s/sweep.csv\n", o->out.c_str());
    else
      std::printf("; shard %d/%d done, `robomill sweep --collect %s` writes sweep.csv\n", s.shard_index,
                  s.shard_count, o->out.c_str());
    if (r.interrupted)
      throw UserError("interrupted: " + std::to_string(r.interrupted_runs) +
                          " runs stopped at their current step (\"interrupted\" in sweep.csv, their rows kept), " +
                          std::to_string(r.not_run) + " not started; " + o->out +
                          "/summary.json says \"status\": \"interrupted\"; the same command (or --resume) redoes "
                          "exactly those",
                      130);
    if (r.complete < r.runs) throw UserError("some runs did not complete (see sweep.csv)", 3);
  });
}

}  // namespace robomill::cli
