#pragma once
// Options shared by the verbs that evaluate a model at a state.
#include <CLI/CLI.hpp>
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/model.hpp"

namespace robomill::cli {

struct StateOptions {
  std::string model;
  std::string q, qd;  // comma-separated numbers, read by resolve_state
  double t = 0;
  std::vector<std::string> inputs;      // name=value
  std::vector<std::string> parameters;  // name=value
};

struct State {
  double t = 0;
  Eigen::VectorXd q, qd, u;
};

void add_state_options(CLI::App* cmd, StateOptions& o);
// Applies --set to the model and returns the state (defaults: the model's initial state).
State resolve_state(Model& model, const StateOptions& o);

}  // namespace robomill::cli
