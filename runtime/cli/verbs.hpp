#pragma once
// Each group of CLI verbs registers itself on the application.
#include <CLI/CLI.hpp>

namespace robomill::cli {
void add_model_verbs(CLI::App& app);       // generate, compile, models, inspect
void add_simulation_verbs(CLI::App& app);  // simulate
void add_milling_verbs(CLI::App& app);     // lobes, mill (runtime/cli/milling_verbs.cpp)
void add_linear_verbs(CLI::App& app);      // modes, frf (runtime/cli/linear_verbs.cpp)
}  // namespace robomill::cli
