#pragma once
// The parts of `robomill modes` and `robomill frf` that take a robot case instead of a model
// (runtime/cli/robot_modes_verbs.cpp).
#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <string>

#include "machining/robot_stability.hpp"

namespace robomill::cli {

// A TOML file with a top-level `model` key: a case, not a model file.
bool is_case_file(const std::string& path);

struct CaseModesOptions {
  std::string case_file, controller = "continuous", out = "results/modes";
  int along_path = 0, first = 3;
  bool along_path_given = false;
};
// JSON on stdout (one pose) or DIR/modes_along_path.{csv,json,png}.
void run_case_modes(const CaseModesOptions& o);

// The tool point's stiffness from its compliance C (m/N): matrix C⁻¹, 1/C_ii and the principal
// values, N/µm; null when C is singular.
nlohmann::ordered_json stiffness_json(const Eigen::Matrix3d& compliance);

// The case's closed loop at its initial pose, the tool frame's rotation there and the model's name.
machining::ClosedLoop case_closed_loop(const std::string& case_file, const std::string& controller,
                                       Eigen::Matrix3d& tool_rotation, std::string& model_name);

}  // namespace robomill::cli
