#pragma once
#include <string>
#include <vector>

#include "codegen.hpp"
#include "core/files.hpp"

namespace robomill::gen {

struct GenerationResult {
  std::string name;   // the model's name
  std::string hash;   // sha256 of the model file
  std::string code;   // the (main) translation unit
  std::vector<std::string> parts;  // the other translation units (NAME_2.cpp, ...), maybe empty
  int dof = 0;
  CodeStatistics stats;
  double seconds = 0;  // wall time of the generation
};

// Model file → C++ source. Throws robomill::UserError("FILE:LINE: ...") for a bad model file.
// translation_units > 1 spreads the parts of long functions over that many files.
GenerationResult generate_model(const std::string& model_file, int translation_units = 1,
                                Formulation formulation = Formulation::recursive,
                                JacobianMethod jacobians = JacobianMethod::by_size);

// File names of a generation's translation units: NAME.cpp, NAME_2.cpp, ...
std::vector<std::string> source_file_names(const GenerationResult& r);

}  // namespace robomill::gen
