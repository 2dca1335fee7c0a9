#pragma once
// Each group of CLI verbs registers itself on the application.
#include <CLI/CLI.hpp>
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
// Runs tools/SCRIPT CSV PNG that way; a failed plot is a warning, not an error.
void plot(const char* script, const std::string& csv, const std::string& png);
std::string shell_quote(const std::string& s);  // 'text' for /bin/sh
}  // namespace robomill::cli
