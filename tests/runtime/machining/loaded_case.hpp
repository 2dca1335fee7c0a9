#pragma once
// A robot case read as `robomill simulate` reads it: the case, its machining tables (applied to
// the case) and its model, for the machining tests.
#include <string>

#include "machining/robot_machining.hpp"
#include "simulate/simulation.hpp"

namespace robomill::test {

inline std::string source(const std::string& path) { return std::string(ROBOMILL_SOURCE_DIR) + "/" + path; }

struct LoadedCase {
  CaseSpec spec;
  machining::MachiningSpec machining;
  Model model;
};

inline LoadedCase load_case(const std::string& case_file) {
  CaseSpec spec = read_case_file(case_file);
  machining::MachiningSpec ms = machining::read_machining(case_file);
  machining::apply_to_case(ms, spec);
  Model model = load_case_model(spec);
  return {spec, ms, model};
}

}  // namespace robomill::test
