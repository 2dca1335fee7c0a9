#include "cli/options.hpp"

#include <cmath>
#include <tuple>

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
    if (used != text.size() - eq - 1 || !std::isfinite(v)) throw std::invalid_argument("trailing");
    return {text.substr(0, eq), v};
  } catch (const std::exception&) {
    throw UserError(std::string(option) + " '" + text + "': the value is not a finite number");
  }
}
// "0.1,0.2": every item a finite number (an empty item is a slip, not a value to drop).
std::vector<double> number_list(const std::string& text, const char* option) {
  std::vector<double> values;
  size_t begin = 0;
  while (true) {
    const size_t end = text.find(',', begin);
    const std::string item = text.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    try {
      size_t used = 0;
      const double v = std::stod(item, &used);
      if (item.find_first_not_of(" ", used) != std::string::npos || !std::isfinite(v)) throw std::invalid_argument(item);
      values.push_back(v);
    } catch (const std::exception&) {
      throw UserError(std::string(option) + " '" + text + "': item " + std::to_string(values.size() + 1) + " ('" + item +
                      "') is not a finite number");
    }
    if (end == std::string::npos) return values;
    begin = end + 1;
  }
}
}  // namespace

void add_state_options(CLI::App* cmd, StateOptions& o) {
  cmd->add_option("--q", o.q, "coordinates, comma-separated (default: the model's initial values)");
  cmd->add_option("--qd", o.qd, "rates, comma-separated (default: the model's initial rates)");
  cmd->add_option("--t", o.t, "time (s)");
  cmd->add_option("--input", o.inputs, "an input, name=value (SI units); repeatable");
  cmd->add_option("--set", o.parameters, "a model parameter, name=value (SI units); repeatable");
}

State resolve_state(Model& model, const StateOptions& o) {
  for (const auto& p : o.parameters) {
    auto [name, value] = name_value(p, "--set");
    set_parameter(model, name, value, "--set " + p);
  }
  check_parameter_values(model);
  if (!std::isfinite(o.t)) throw UserError("--t must be a finite time (s)");
  State s;
  s.t = o.t;
  s.q = model.initial_q;
  s.qd = model.initial_qd;
  s.u = Eigen::VectorXd::Zero(model.nu);
  for (auto [text, option, target] : {std::tuple{&o.q, "--q", &s.q}, std::tuple{&o.qd, "--qd", &s.qd}}) {
    if (text->empty()) continue;
    const std::vector<double> v = number_list(*text, option);
    if (static_cast<int>(v.size()) != model.nq)
      throw UserError(std::string(option) + " has " + std::to_string(v.size()) + " values; model " + model.name + " has " +
                      std::to_string(model.nq) + " coordinates");
    *target = Eigen::Map<const Eigen::VectorXd>(v.data(), model.nq);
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
