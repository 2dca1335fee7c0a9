#pragma once
// The C++ printer: straight-line code, one named temporary per graph node, trig hoisted, small
// integer powers unrolled, numbers printed with 17 significant digits, parameter-only quantities
// moved into the constants() function that runs once per parameter set.
#include <string>
#include <vector>

#include "mechanics.hpp"

namespace robomill::gen {

// Above this many coordinates no forward_dynamics() is written (the runtime factorizes M): the
// straight-line factorization grows as n^3 / 6, and a flexible model's M and f dwarf it anyway.
constexpr int forward_dynamics_max_coordinates = 24;

struct OperationCount {
  long additions = 0, multiplications = 0, divisions = 0, calls = 0;
  long total() const { return additions + multiplications + divisions + calls; }
};

struct CodeStatistics {
  OperationCount dynamics, jacobians, energy, outputs, constants, frames;
  OperationCount residual;  // mass_times_acceleration: M qdd and f, no M
  OperationCount forward;   // forward_dynamics: M and f, then qdd = M^-1 f (0: not written)
  long temporaries = 0;
};

// The generated code of a model: the main translation unit (all entry points and the model
// description) and, for long functions cut into parts, translation_units - 1 more holding parts
// (some possibly empty), to be compiled in parallel and linked together.
struct GeneratedSource {
  std::string main;
  std::vector<std::string> parts;
};
GeneratedSource generate_sources(const Equations& eq, const std::string& source_label,
                                 const std::string& source_hash, CodeStatistics& stats, int translation_units);

// The whole generated code for a model in one translation unit. `source_label` is the model file's name as
// shown in the header (no directories, so the output does not depend on where it was generated).
std::string generate_cpp(const Equations& eq, const std::string& source_label,
                         const std::string& source_hash, CodeStatistics& stats);

}  // namespace robomill::gen
