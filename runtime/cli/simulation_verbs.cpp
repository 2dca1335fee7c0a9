// simulate CASE.toml [--out DIR] [--quiet] [--plots background|wait|none]
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli/verbs.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "core/progress.hpp"
#include "core/stop.hpp"
#include "machining/robot_machining.hpp"
#include "replay/replay.hpp"
#include "simulate/simulation.hpp"

namespace robomill::cli {

void add_simulation_verbs(CLI::App& app) {
  auto* cmd = app.add_subcommand("simulate", "Simulate a case file: DIR/timeseries.csv and DIR/summary.json (a machining run also DIR/surface.csv, and surface.png as --plots says)");
  auto file = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>("results");
  cmd->add_option("case", *file, "case file (TOML)")->required();
  cmd->add_option("--out", *out, "output directory (default: results)");
  auto quiet = std::make_shared<bool>(false);
  cmd->add_flag("--quiet", *quiet, "no progress line on stderr");
  auto frames = std::make_shared<bool>(false), replay = std::make_shared<bool>(false);
  cmd->add_flag("--frames", *frames, "record every frame's pose per output row: DIR/frames.csv (as frames = true)");
  cmd->add_flag("--replay", *replay, "--frames, then DIR/replay.html, the run in 3-D (as robomill replay DIR)");
  auto no_clobber = std::make_shared<bool>(false);
  cmd->add_flag("--no-clobber", *no_clobber, "refuse an --out that holds a previous run (default: its files are replaced)");
  auto plots = std::make_shared<std::string>();
  add_plots_option(cmd, plots);
  cmd->callback([file, out, quiet, frames, replay, no_clobber, plots] {
    CaseSpec spec = read_case_file(*file);
    if (*frames || *replay) spec.record_frames = true;
    const machining::MachiningSpec machining_spec = machining::read_machining(*file);
    machining::apply_to_case(machining_spec, spec);
    const Model model = load_case_model(spec);  // every name checked before anything is written
    std::unique_ptr<machining::RobotMachining> machining;
    if (!machining_spec.empty())
      machining = std::make_unique<machining::RobotMachining>(machining_spec, spec, model);
    prepare_run_directory(*out, *no_clobber);  // only now that the whole input is checked
    if (spec.record_frames && machining && machining->scene()) replay::write_scene_json(*out, *machining->scene());
    // Ctrl-C or SIGTERM: the run ends after its current step, with what it has written
    install_stop_handlers();
    ProgressLine progress("simulate", spec.duration, "s", !*quiet);
    RunLimits limits;
    limits.stop = &stop_requested();
    limits.progress = [&progress](double t) { progress.update(t); };
    const SimulationSummary s = run_simulation(spec, model, *out, machining ? machining->inputs() : nullptr,
                                               machining.get(), limits);
    progress.finish();
    if (machining) machining->write_outputs(*out);  // also after a failed run: what was cut so far
    std::printf("%s: %s, %ld steps to t = %.6g s in %.3f s; %ld rows in %s/timeseries.csv\n", model.name.c_str(),
                s.status.c_str(), s.steps, s.end_time, s.wall_seconds, s.rows, out->c_str());
    if (*replay) std::printf("replay: %s\n", replay::write_replay(*out).c_str());  // also of a failed run
    // last, once every file of the run is written: the plotter reads finished files
    if (machining && machining->surface())
      plot("plot_surface.py", (std::filesystem::path(*out) / "surface.csv").string(),
           (std::filesystem::path(*out) / "surface.png").string(), plot_mode(*plots));
    else if (machining && machining->workpiece())  // the dexel stock (docs/stock.md)
      plot("plot_stock_height.py", (std::filesystem::path(*out) / "stock_height.csv").string(),
           (std::filesystem::path(*out) / "stock_height.png").string(), plot_mode(*plots));
    std::fflush(stdout);
    if (s.status == "interrupted")
      throw UserError("interrupted at t = " + std::to_string(s.end_time) + " s; " + *out +
                          "/summary.json says \"status\": \"interrupted\"",
                      130);
    if (s.status != "complete") throw UserError("simulation stopped early: " + s.message, 3);
  });
}

void add_replay_verbs(CLI::App& app) {
  auto* cmd = app.add_subcommand("replay", "RUN_DIR/replay.html: the run in 3-D (a run simulated with --frames)");
  auto dir = std::make_shared<std::string>();
  auto settings = std::make_shared<replay::ReplaySettings>();
  cmd->add_option("run_dir", *dir, "run directory (frames.csv, frames.json, timeseries.csv, ...)")->required();
  cmd->add_option("--out", settings->out, "the page (default: RUN_DIR/replay.html)");
  cmd->add_option("--max-samples", settings->max_samples, "longer runs are decimated to this many poses (default 3000)");
  cmd->add_option("--scale", settings->deformation_scale, "the page's initial deformation scale of the beams (default 1)");
  cmd->callback([dir, settings] { std::printf("%s\n", replay::write_replay(*dir, *settings).c_str()); });
}

}  // namespace robomill::cli
