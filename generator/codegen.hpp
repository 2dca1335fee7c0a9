#pragma once
// The C++ printer: straight-line code, one named temporary per graph node, trig hoisted, small
// integer powers unrolled, numbers printed with 17 significant digits, parameter-only quantities
// moved into the constants() function that runs once per parameter set.
#include <string>

#include "mechanics.hpp"

namespace robomill::gen {

struct OperationCount {
  long additions = 0, multiplications = 0, divisions = 0, calls = 0;
  long total() const { return additions + multiplications + divisions + calls; }
};

struct CodeStatistics {
  OperationCount dynamics, jacobians, energy, outputs, constants;
  long temporaries = 0;
};

// The whole generated translation unit for a model. `source_label` is the model file's name as
// shown in the header (no directories, so the output does not depend on where it was generated).
std::string generate_cpp(const Equations& eq, const std::string& source_label,
                         const std::string& source_hash, CodeStatistics& stats);

}  // namespace robomill::gen
