#include "cli/options.hpp"

#include "core/error.hpp"

namespace robomill::cli {
namespace {
std::pair<std::string, double> name_value(const std::string& text, const char* option) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw UserError(std::string(option) + " '" + text + "': expected name=value");
  try {
    size_t used = 0;
    double v = std::stod(text.substr(eq + 1), &used);
    if (used != text.size() - eq - 1) throw std::invalid_argument("trailing");
    return {text.substr(0, eq), v};
  } catch (const std::exception&) {
    throw UserError(std::string(option) + " '" + text + "': the value is not a number");
  }
}
}  // namespace

void add_state_options(CLI::App* cmd, StateOptions& o) {
  cmd->add_option("--q", o.q, "coordinates, comma-separated (default: the model's initial values)")->delimiter(',');
  cmd->add_option("--qd", o.qd, "rates, comma-separated (default: the model's initial rates)")->delimiter(',');
  cmd->add_option("--t", o.t, "time (s)");
  cmd->add_option("--input", o.inputs, "an input, name=value (SI units); repeatable");
  cmd->add_option("--set", o.parameters, "a model parameter, name=value (SI units); repeatable");
}

State resolve_state(Model& model, const StateOptions& o) {
  for (const auto& p : o.parameters) {
    auto [name, value] = name_value(p, "--set");
    set_parameter(model, name, value);
  }
  State s;
  s.t = o.t;
  s.q = model.initial_q;
  s.qd = model.initial_qd;
  s.u = Eigen::VectorXd::Zero(model.nu);
  if (!o.q.empty()) {
    if (static_cast<int>(o.q.size()) != model.nq)
      throw UserError("--q has " + std::to_string(o.q.size()) + " values; model " + model.name + " has " +
                      std::to_string(model.nq) + " coordinates");
    s.q = Eigen::Map<const Eigen::VectorXd>(o.q.data(), model.nq);
  }
  if (!o.qd.empty()) {
    if (static_cast<int>(o.qd.size()) != model.nq)
      throw UserError("--qd has " + std::to_string(o.qd.size()) + " values; model " + model.name + " has " +
                      std::to_string(model.nq) + " coordinates");
    s.qd = Eigen::Map<const Eigen::VectorXd>(o.qd.data(), model.nq);
  }
  for (const auto& in : o.inputs) {
    auto [name, value] = name_value(in, "--input");
    const int i = model.input_index(name);
    if (i < 0) throw UserError("model " + model.name + " has no input '" + name + "'");
    s.u[i] = value;
  }
  return s;
}

}  // namespace robomill::cli
