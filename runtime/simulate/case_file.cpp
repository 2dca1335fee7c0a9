#include "simulate/case_file.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <toml++/toml.h>

#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/parameter_checks.hpp"
#include "core/toml_input.hpp"
#include "core/registry.hpp"

namespace robomill {

double TimeFunction::operator()(double t) const {
  switch (kind) {
    case constant: return value;
    case step: return t < time ? before : after;
    case ramp: return value + slope * std::max(0.0, t - start);
    case sine: return value + amplitude * std::sin(2 * M_PI * frequency * t + phase);
  }
  return value;
}

namespace {
int line_of(const toml::node& n) { return toml_line(n); }

struct CaseReader {
  std::string file;
  [[noreturn]] void fail(int line, const std::string& what) const {
    throw UserError(file + ":" + std::to_string(line) + ": " + what);
  }
  double number(const toml::node& n, const std::string& what) const {
    if (!n.is_number()) fail(line_of(n), what + " must be a number");
    const double v = *n.value<double>();
    // NaN and infinities are never a time, a parameter or an initial value
    if (!std::isfinite(v)) fail(line_of(n), what + " must be a finite number");
    return v;
  }
  // An initial value or an input: finite and, as a parameter, at most 1e15 in magnitude in SI
  // units (core/parameter_checks.hpp: 1e300 rad or V overflows the first step)
  double bounded(const toml::node& n, const std::string& what) const {
    const double v = number(n, what);
    if (std::abs(v) > max_parameter_magnitude) fail(line_of(n), what + " " + check_magnitude(ROBOMILL_CHECK_POSITIVE, &v));
    return v;
  }
  double positive(const toml::node& n, const std::string& what) const {
    const double v = number(n, what);
    if (!(v > 0)) fail(line_of(n), what + " must be positive");
    return v;
  }
  void known(const toml::table& t, std::initializer_list<const char*> keys, const std::string& where) const {
    check_known_keys(t, keys, where, file);
  }
};
}  // namespace

CaseSpec read_case_file(const std::string& path) {
  CaseReader r{path};
  const toml::table root = parse_case_file(path);
  CaseSpec c;
  c.file = path;
  // [controller], [trajectory] and [milling] belong to robot machining (machining/robot_machining)
  r.known(root, {"model", "duration", "output_step", "description", "parameters", "initial", "inputs", "integrator",
                 "controller", "trajectory", "milling", "frames"},
          "the case file");
  const toml::node* model = root.get("model");
  if (!model || !model->is_string()) r.fail(1, "the case needs 'model' (a shipped model name or a model file)");
  c.model = *model->value<std::string>();
  if (c.model.find(".toml") != std::string::npos) {
    std::filesystem::path p(c.model);
    if (p.is_relative()) p = std::filesystem::path(path).parent_path() / p;
    c.model = p.lexically_normal().string();
  }
  if (const auto* n = root.get("duration")) c.duration = r.number(*n, "'duration'");
  if (!(c.duration > 0)) r.fail(root.get("duration") ? line_of(*root.get("duration")) : 1, "'duration' must be positive (s)");
  if (const auto* n = root.get("output_step")) {
    c.output_step = r.number(*n, "'output_step'");
    if (!(c.output_step > 0)) r.fail(line_of(*n), "'output_step' must be positive (s)");
  }
  if (const auto* n = root.get("frames")) {
    if (n->is_boolean()) {
      c.record_frames = *n->value<bool>();
    } else if (n->is_string() && (*n->value<std::string>() == "csv" || *n->value<std::string>() == "binary")) {
      c.record_frames = true;
      c.frames_format = *n->value<std::string>();
    } else {
      r.fail(line_of(*n), "'frames' must be true, false, \"csv\" or \"binary\" (record every frame's pose: frames.csv or frames.bin)");
    }
    c.lines["frames"] = line_of(*n);
  }
  // a run is its rows: an output step longer than the run would leave only the initial state
  if (c.output_step > c.duration)
    r.fail(line_of(root.get("output_step") ? *root.get("output_step") : *root.get("duration")),
           "'output_step' must not exceed 'duration' (s)");
  // bounded before anything is allocated or written (1e8 rows of a CSV are gigabytes)
  if (c.duration / c.output_step > 1e8)
    r.fail(line_of(root.get("output_step") ? *root.get("output_step") : *root.get("duration")),
           "'duration' / 'output_step' is more than 1e8 output rows");
  if (const auto* t = root["parameters"].as_table())
    for (auto&& [k, v] : *t) {
      c.parameters.emplace_back(std::string(k.str()), r.number(v, "parameter '" + std::string(k.str()) + "'"));
      c.lines["parameters." + std::string(k.str())] = line_of(v);
    }
  if (const auto* t = root["initial"].as_table())
    for (auto&& [k, v] : *t) {
      c.lines["initial." + std::string(k.str())] = line_of(v);
      if (k.str() == "equilibrium") {  // not a coordinate: start at rest in the statics
        if (!v.is_boolean()) r.fail(line_of(v), "'equilibrium' must be true or false (start at rest in the statics)");
        c.equilibrium = *v.value<bool>();
        continue;
      }
      c.initial[std::string(k.str())] = r.bounded(v, "initial value '" + std::string(k.str()) + "'");
    }
  if (const auto* t = root["inputs"].as_table()) {
    for (auto&& [k, v] : *t) {
      const std::string name(k.str());
      c.lines["inputs." + name] = line_of(v);
      TimeFunction f;
      if (v.is_number()) {
        f.value = r.bounded(v, "input '" + name + "'");
      } else if (const auto* ft = v.as_table()) {
        const std::string where = "input '" + name + "'";
        r.known(*ft, {"function", "value", "offset", "time", "before", "after", "start", "slope", "amplitude", "frequency", "phase"}, where);
        const auto kind = (*ft)["function"].value<std::string>();
        if (!kind) r.fail(line_of(v), where + " needs 'function' (constant, step, ramp or sine)");
        auto get = [&](const char* key, double fallback) {
          const toml::node* n = ft->get(key);
          return n ? r.bounded(*n, where + " '" + key + "'") : fallback;
        };
        f.value = get("value", get("offset", 0));
        if (*kind == "constant") f.kind = TimeFunction::constant;
        else if (*kind == "step") { f.kind = TimeFunction::step; f.time = get("time", 0); f.before = get("before", 0); f.after = get("after", 0); }
        else if (*kind == "ramp") { f.kind = TimeFunction::ramp; f.start = get("start", 0); f.slope = get("slope", 0); }
        else if (*kind == "sine") { f.kind = TimeFunction::sine; f.amplitude = get("amplitude", 0); f.frequency = get("frequency", 0); f.phase = get("phase", 0); }
        else r.fail(line_of(*ft->get("function")), where + ": unknown function '" + *kind + "' (constant, step, ramp, sine)");
      } else {
        r.fail(line_of(v), "input '" + name + "' must be a number or a table with 'function'");
      }
      c.inputs.emplace_back(name, f);
    }
  }
  if (const auto* t = root["integrator"].as_table()) {
    r.known(*t, {"method", "step", "rho_infinity", "tolerance", "max_iterations", "jacobian_refresh", "relative_tolerance", "absolute_tolerance", "max_steps"}, "[integrator]");
    auto& s = c.integrator;
    if (const auto* n = t->get("method")) {
      if (!n->is_string()) r.fail(line_of(*n), "'method' must be a string");
      s.method = *n->value<std::string>();
      if (s.method != "generalized-alpha" && s.method != "trapezoidal" && s.method != "cvode")
        r.fail(line_of(*n), "unknown integrator '" + s.method + "' (generalized-alpha, trapezoidal, cvode)");
    }
    if (const auto* n = t->get("step")) { s.step = r.number(*n, "'step'"); if (!(s.step > 0)) r.fail(line_of(*n), "'step' must be positive (s)"); }
    if (const auto* n = t->get("rho_infinity")) { s.rho_infinity = r.number(*n, "'rho_infinity'"); if (!(s.rho_infinity >= 0 && s.rho_infinity <= 1)) r.fail(line_of(*n), "'rho_infinity' must lie in [0, 1]"); }
    // Both are relative (Newton: residual against the size of the forces; CVODE: local error
    // against the state). Below 1e-15 double precision (16 digits) cannot meet them, so every run
    // fails; above 1e-2 a step is accepted on a wrong answer, so every run "completes" wrongly.
    auto relative = [&](const toml::node& n, const char* what) {
      const double v = r.positive(n, what);
      if (!(v >= 1e-15 && v <= 1e-2)) r.fail(line_of(n), std::string(what) + " must lie in [1e-15, 1e-2] (a relative tolerance)");
      return v;
    };
    if (const auto* n = t->get("tolerance")) s.tolerance = relative(*n, "'tolerance'");
    if (const auto* n = t->get("max_iterations")) {
      const double v = r.number(*n, "'max_iterations'");
      if (!(v >= 1 && v <= 1000 && v == std::floor(v))) r.fail(line_of(*n), "'max_iterations' must be a whole number from 1 to 1000");
      s.max_iterations = static_cast<int>(v);
    }
    if (const auto* n = t->get("jacobian_refresh")) {
      const double v = r.number(*n, "'jacobian_refresh'");
      if (v < 0 || v != std::floor(v)) r.fail(line_of(*n), "'jacobian_refresh' must be 0 (keep across steps) or a positive integer");
      s.jacobian_refresh = static_cast<int>(v);
    }
    if (const auto* n = t->get("relative_tolerance")) s.relative_tolerance = relative(*n, "'relative_tolerance'");
    if (const auto* n = t->get("absolute_tolerance")) {
      s.absolute_tolerance = r.positive(*n, "'absolute_tolerance'");
      // in the coordinates' units (m, rad): an error of more than 1 m or 1 rad accepts anything
      if (s.absolute_tolerance > 1) r.fail(line_of(*n), "'absolute_tolerance' must be at most 1 (m or rad of the coordinates)");
    }
    if (const auto* n = t->get("max_steps")) {
      const double v = r.number(*n, "'max_steps'");
      if (!(v >= 1 && v <= 1e9 && v == std::floor(v))) r.fail(line_of(*n), "'max_steps' must be a whole number from 1 to 1e9");
      s.max_steps = static_cast<long>(v);
    }
    if (s.method == "trapezoidal") s.rho_infinity = 1.0;
    if (const auto* n = t->get("step")) c.lines["integrator.step"] = line_of(*n);
  }
  if (const auto* n = root.get("duration")) c.lines["duration"] = line_of(*n);
  check_step_count(c, c.integrator.step, "integrator.step", "'step'");
  // (a step longer than an output interval is cut at each row; one longer than the run is a slip)
  if (c.integrator.method != "cvode" && c.integrator.step > c.duration)
    r.fail(c.lines.count("integrator.step") ? c.lines["integrator.step"] : 1, "'step' must not exceed 'duration' (s)");
  return c;
}

std::string step_count_problem(const CaseSpec& spec, double step, const std::string& what) {
  if (spec.integrator.method == "cvode") return "";  // its own steps, bounded per output row by max_steps
  const double steps = spec.duration / step;
  if (steps <= max_integration_steps) return "";
  char text[240];
  std::snprintf(text, sizeof text,
                "%s = %g s makes 'duration' / step = %.3g integration steps, more than %.0e (days of computing; "
                "a step in ms or us written as s?)",
                what.c_str(), step, steps, max_integration_steps);
  return text;
}

void check_step_count(const CaseSpec& spec, double step, const std::string& key, const std::string& what) {
  const std::string problem = step_count_problem(spec, step, what);
  if (!problem.empty()) throw UserError(spec.where(spec.lines.count(key) ? key : "duration") + ": " + problem);
}

int initial_target(const Model& model, const std::string& name, bool& rate) {
  rate = name.size() > 4 && name.compare(name.size() - 4, 4, "_dot") == 0;
  return model.coordinate_index(rate ? name.substr(0, name.size() - 4) : name);
}

void initial_state(const Model& model, const CaseSpec& spec, Eigen::VectorXd& q, Eigen::VectorXd& qd) {
  q = model.initial_q, qd = model.initial_qd;
  for (const auto& [name, value] : spec.initial) {
    bool rate;
    const int i = initial_target(model, name, rate);
    if (i >= 0) (rate ? qd : q)[i] = value;
  }
}

Model load_case_model(const CaseSpec& spec) { return configure_case_model(spec, load_model(spec.model)); }

Model configure_case_model(const CaseSpec& spec, Model model) {
  for (const auto& [name, value] : spec.parameters) {
    if (model.parameter_index(name) < 0)
      throw UserError(spec.where("parameters." + name) + ": model " + model.name + " has no parameter '" + name + "'");
    set_parameter(model, name, value, spec.where("parameters." + name));
  }
  check_parameter_values(model);  // once all of them are set: a quantity may combine several
  for (const auto& [name, value] : spec.initial) {
    bool rate;
    if (initial_target(model, name, rate) < 0)
      throw UserError(spec.where("initial." + name) + ": [initial] '" + name + "': model " + model.name +
                      " has no coordinate '" + (rate ? name.substr(0, name.size() - 4) : name) + "'");
  }
  for (const auto& [name, f] : spec.inputs)
    if (model.input_index(name) < 0)
      throw UserError(spec.where("inputs." + name) + ": [inputs] '" + name + "': model " + model.name +
                      " has no input '" + name + "'");
  return model;
}

TimeFunctionInputs::TimeFunctionInputs(const Model& model, const CaseSpec& spec) {
  for (const auto& [name, f] : spec.inputs) functions_.emplace_back(model.input_index(name), f);
}

void TimeFunctionInputs::evaluate(double t, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd& u) {
  for (const auto& [i, f] : functions_) u[i] = f(t);
}

}  // namespace robomill
