#pragma once
// How a model reaches the runtime: the shipped models are compiled into robomill; any other
// model file is generated and compiled on first use into a shared library cached by its hash.
#include <string>
#include <vector>

#include "core/model.hpp"

namespace robomill {

std::vector<std::string> shipped_model_names();

// A shipped model's name, or the path of a model file (compiled and cached on first use).
Model load_model(const std::string& name_or_path, bool verbose = false);

struct CompiledModel {
  std::string library;  // path of the shared library
  bool cached = false;  // true when it was already there
  double generate_seconds = 0, compile_seconds = 0;
};

// Generates and compiles a model file with the system compiler and robomill's flags.
CompiledModel compile_model_file(const std::string& model_file, bool verbose = false);

// Where compiled models are kept: $ROBOMILL_CACHE, else $XDG_CACHE_HOME/robomill, else ~/.cache/robomill.
std::string model_cache_directory();

}  // namespace robomill
