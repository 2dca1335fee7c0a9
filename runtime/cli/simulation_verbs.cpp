// simulate CASE.toml [--out DIR] [--quiet]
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
#include "simulate/simulation.hpp"

namespace robomill::cli {

void add_simulation_verbs(CLI::App& app) {
  auto* cmd = app.add_subcommand("simulate", "Simulate a case file: DIR/timeseries.csv and DIR/summary.json");
  auto file = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>("results");
  cmd->add_option("case", *file, "case file (TOML)")->required();
  cmd->add_option("--out", *out, "output directory (default: results)");
  auto quiet = std::make_shared<bool>(false);
  cmd->add_flag("--quiet", *quiet, "no progress line on stderr");
  auto no_clobber = std::make_shared<bool>(false);
  cmd->add_flag("--no-clobber", *no_clobber, "refuse an --out that holds a previous run (default: its files are replaced)");
  cmd->callback([file, out, quiet, no_clobber] {
    CaseSpec spec = read_case_file(*file);
    const machining::MachiningSpec machining_spec = machining::read_machining(*file);
    machining::apply_to_case(machining_spec, spec);
    const Model model = load_case_model(spec);  // every name checked before anything is written
    std::unique_ptr<machining::RobotMachining> machining;
    if (!machining_spec.empty())
      machining = std::make_unique<machining::RobotMachining>(machining_spec, spec, model);
    prepare_run_directory(*out, *no_clobber);  // only now that the whole input is checked
    // Ctrl-C or SIGTERM: the run ends after its current step, with what it has written
    install_stop_handlers();
    ProgressLine progress("simulate", spec.duration, "s", !*quiet);
    RunLimits limits;
    limits.stop = &stop_requested();
    limits.progress = [&progress](double t) { progress.update(t); };
    const SimulationSummary s = run_simulation(spec, model, *out, machining ? machining->inputs() : nullptr,
                                               machining.get(), limits);
    progress.finish();
    if (machining) {
      machining->write_outputs(*out);  // also after a failed run: what was cut so far
      if (machining->surface())
        plot("plot_surface.py", (std::filesystem::path(*out) / "surface.csv").string(),
             (std::filesystem::path(*out) / "surface.png").string());
    }
    std::printf("%s: %s, %ld steps to t = %.6g s in %.3f s; %ld rows in %s/timeseries.csv\n", model.name.c_str(),
                s.status.c_str(), s.steps, s.end_time, s.wall_seconds, s.rows, out->c_str());
    if (s.status == "interrupted")
      throw UserError("interrupted at t = " + std::to_string(s.end_time) + " s; " + *out +
                          "/summary.json says \"status\": \"interrupted\"",
                      130);
    if (s.status != "complete") throw UserError("simulation stopped early: " + s.message, 3);
  });
}

}  // namespace robomill::cli
