#include "generate.hpp"

#include <chrono>
#include <filesystem>

#include "core/error.hpp"
#include "core/sha256.hpp"

namespace robomill::gen {

GenerationResult generate_model(const std::string& model_file, int translation_units, Formulation formulation,
                                JacobianMethod jacobians) {
  const auto start = std::chrono::steady_clock::now();
  const ModelSpec spec = read_model_file(model_file);
  Equations eq;
  try {
    build_equations(spec, eq, formulation, jacobians);
  } catch (const UserError&) {
    throw;
  } catch (const std::exception& e) {
    // CLN's numeric failures (overflow, NaN) in the symbolic work: a mistake of the file's numbers
    throw UserError(model_file + ": the equations cannot be built (" + e.what() +
                    "): a number of the model too large or not a number?");
  }
  GenerationResult r;
  r.name = spec.name;
  r.hash = sha256_hex(spec.source);
  r.dof = eq.n;
  const std::string label = std::filesystem::path(model_file).filename().string();
  try {
    GeneratedSource source = generate_sources(eq, label, r.hash, r.stats, translation_units);
    r.code = std::move(source.main);
    r.parts = std::move(source.parts);
  } catch (const std::runtime_error& e) {
    throw UserError(model_file + ":" + std::to_string(spec.line_of_name) + ": " + e.what());
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

std::vector<std::string> source_file_names(const GenerationResult& r) {
  std::vector<std::string> names = {r.name + ".cpp"};
  for (size_t k = 0; k < r.parts.size(); ++k) names.push_back(r.name + "_" + std::to_string(k + 2) + ".cpp");
  return names;
}

}  // namespace robomill::gen
