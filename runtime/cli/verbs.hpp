#pragma once
// Each group of CLI verbs registers itself on the application.
#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

namespace robomill::cli {
void add_model_verbs(CLI::App& app);       // generate, compile, models, inspect
void add_simulation_verbs(CLI::App& app);  // simulate
void add_replay_verbs(CLI::App& app);      // replay (runtime/cli/simulation_verbs.cpp)
void add_milling_verbs(CLI::App& app);     // lobes, mill (runtime/cli/milling_verbs.cpp)
void add_linear_verbs(CLI::App& app);      // modes, frf (runtime/cli/linear_verbs.cpp)
void add_batch_verbs(CLI::App& app);       // sweep (runtime/cli/batch_verbs.cpp)
void add_plot_verbs(CLI::App& app);        // plot (runtime/cli/plot_verbs.cpp)
void add_stability_verbs(CLI::App& app);   // stability (runtime/cli/stability_verbs.cpp)
// Runs tools/SCRIPT ARGS... with the Python the build found (ROBOMILL_PYTHON); returns its exit code.
int run_tool_script(const std::string& script, const std::vector<std::string>& args);
// When a verb draws its PNGs after its run (--plots): wait for the plotter, start it detached
// and return at once (its PNG appears a second or so later), or not at all (robomill plot DIR).
enum class PlotMode { wait, background, none };
// background when standard output is a terminal (a person waits at the prompt), else none: a
// script or a loop of runs never spawns a plotter per run unless it asks.
PlotMode default_plot_mode();
// --plots background|wait|none on `cmd`, into `mode` ("" when not given: the default above)
void add_plots_option(CLI::App* cmd, std::shared_ptr<std::string> mode);
PlotMode plot_mode(const std::string& mode);
// Runs tools/SCRIPT CSV PNG that way; a failed plot is a warning, not an error.
void plot(const char* script, const std::string& csv, const std::string& png, PlotMode mode = PlotMode::wait);
std::string shell_quote(const std::string& s);  // 'text' for /bin/sh
}  // namespace robomill::cli
