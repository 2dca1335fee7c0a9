#pragma once
// The model-file loader: generates a model file's equations (generator/) and compiles them with
// the system compiler into a shared library cached by the file's hash. It sits above both the
// generator and the runtime; programs that accept model files install it into the runtime's
// registry with install_model_file_loader().
#include <string>

#include "core/registry.hpp"
#include "mechanics.hpp"

namespace robomill {

struct CompileOptions {
  gen::Formulation formulation = gen::Formulation::recursive;
  bool optimize = true;  // -O2; false: -O0 (a quick build of a reference, for the tests)
  gen::JacobianMethod jacobians = gen::JacobianMethod::by_size;
};

// Generates and compiles a model file with the system compiler and robomill's flags.
CompiledModel compile_model_file(const std::string& model_file, bool verbose = false,
                                 const CompileOptions& options = {});

// Makes load_model() accept model files (through compile_model_file).
void install_model_file_loader();

}  // namespace robomill
