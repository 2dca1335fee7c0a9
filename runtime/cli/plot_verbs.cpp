// robomill plot RUN_DIR [--out DIR]: the plots that fit a run, drawn by tools/plot_run.py with the
// Python the build found (ROBOMILL_PYTHON, the one with matplotlib), never the first python3 on PATH.
#include <cstdlib>
#include <filesystem>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli/verbs.hpp"
#include "core/error.hpp"
#include "core/run_program.hpp"
#include "core/tools_dir.hpp"

namespace robomill::cli {
namespace fs = std::filesystem;

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The script runs from an argument vector (no shell): a run directory named $(...) is a name.
int run_tool_script(const std::string& script, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {ROBOMILL_PYTHON, tools_directory() + "/" + script};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_program(argv);
}

void plot(const char* script, const std::string& csv, const std::string& png, PlotMode mode) {
  if (mode == PlotMode::none) return;
  if (mode == PlotMode::wait) {
    if (run_tool_script(script, {csv, png}) != 0)
      std::cerr << "warning: " << script << " failed; " << png << " was not written\n";
    return;
  }
  // background: the run's files are complete, so the plotter reads a finished CSV; it writes the
  // PNG by rename (tools/plot_common.py), never half a picture. Niced: the user's next command
  // on a 2-core machine comes first.
  const std::string log = (fs::path(png).parent_path() / "plots.log").string();
  const pid_t pid = start_detached_program({ROBOMILL_PYTHON, tools_directory() + "/" + script, csv, png}, log);
  if (pid <= 0) {
    std::cerr << "warning: cannot start " << ROBOMILL_PYTHON << " for " << script << "; " << png
              << " was not written\n";
    return;
  }
  setpriority(PRIO_PROCESS, pid, 10);
  std::printf("%s: drawn in the background (process %d, a second or so; errors in %s)\n", png.c_str(),
              static_cast<int>(pid), log.c_str());
}

PlotMode default_plot_mode() { return isatty(STDOUT_FILENO) ? PlotMode::background : PlotMode::none; }

void add_plots_option(CLI::App* cmd, std::shared_ptr<std::string> mode) {
  cmd->add_option("--plots", *mode,
                  "when PNGs are drawn: background (after the run, the command returns at once; the default "
                  "at a terminal), wait (before returning), none (the default when output is not a terminal: "
                  "scripts and loops; robomill plot DIR draws them later)")
      ->check(CLI::IsMember({"background", "wait", "none"}));
}

PlotMode plot_mode(const std::string& mode) {
  if (mode == "background") return PlotMode::background;
  if (mode == "wait") return PlotMode::wait;
  if (mode == "none") return PlotMode::none;
  return default_plot_mode();
}

void add_plot_verbs(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "plot", "Draw the plots that fit a simulate run (time series; tool point, tracking, 3-D error, force, surface)");
  auto run = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("run_dir", *run, "a directory written by robomill simulate")->required();
  cmd->add_option("--out", *out, "where the PNGs go (default: the run directory)");
  cmd->callback([cmd, run, out] {
    if (cmd->count("--out") && out->empty()) throw UserError("--out: the output directory's name is empty");
    if (!fs::is_regular_file(fs::path(*run) / "timeseries.csv"))
      throw UserError(*run + ": no timeseries.csv here (not a directory written by robomill simulate)");
    const std::string dir = out->empty() ? *run : *out;
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw UserError(dir + ": cannot create the output directory (" + ec.message() + ")");
    const int code = run_tool_script("plot_run.py", {*run, dir});
    if (code != 0)
      throw UserError("robomill plot: " + tools_directory() + "/plot_run.py failed (exit " +
                          std::to_string(code) + ", Python " + ROBOMILL_PYTHON + ")",
                      code == 2 ? 2 : 1);  // 2: the run's files are unusable
  });
}

}  // namespace robomill::cli
