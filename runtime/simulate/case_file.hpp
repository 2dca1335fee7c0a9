#pragma once
// A simulation case (TOML): which model, its parameters and initial state, the inputs as
// functions of time, the integrator and the output rate. See docs/case-file.md.
#include <map>
#include <string>
#include <vector>

#include "core/model.hpp"
#include "integrators/inputs.hpp"

namespace robomill {

struct TimeFunction {
  enum Kind { constant, step, ramp, sine } kind = constant;
  double value = 0;                                   // constant / offset
  double time = 0, before = 0, after = 0;             // step
  double start = 0, slope = 0;                        // ramp: value + slope * max(0, t - start)
  double amplitude = 0, frequency = 0, phase = 0;     // sine: value + amplitude sin(2 pi f t + phase)
  double operator()(double t) const;
};

struct IntegratorSettings {
  std::string method = "generalized-alpha";  // generalized-alpha | trapezoidal | cvode
  double step = 1e-3;                        // s (fixed-step methods)
  double rho_infinity = 1.0;
  double tolerance = 1e-10;
  int max_iterations = 30;
  int jacobian_refresh = 0;  // 0: keep the Newton matrix across steps while it converges fast
  double relative_tolerance = 1e-8, absolute_tolerance = 1e-10;  // cvode
  long max_steps = 1000000;                                       // cvode, per output interval
};

struct CaseSpec {
  std::string file;
  std::string model;  // shipped name or resolved path of a model file
  double duration = 1.0, output_step = 0.01;
  std::vector<std::pair<std::string, double>> parameters;
  std::map<std::string, double> initial;  // coordinate or coordinate_dot → value
  // [initial] equilibrium = true: the run starts at rest in the statics (control/equilibrium.hpp),
  // solved by machining::apply_to_case into `initial` (every coordinate and rate) and
  // `equilibrium_inputs` (nu: the inputs that hold it, the actuators' included)
  bool equilibrium = false;
  std::vector<double> equilibrium_inputs;
  std::vector<std::pair<std::string, TimeFunction>> inputs;
  IntegratorSettings integrator;
  bool record_frames = false;  // `frames = true`: DIR/frames.csv, every frame's pose per row
  std::string frames_format = "auto";  // auto (binary when large), csv or binary (`frames = "binary"`)
  std::map<std::string, int> lines;  // "parameters.Kr" -> its line in the file
  // "FILE:LINE" of a key (just "FILE" if unknown), for errors found after reading
  std::string where(const std::string& key) const {
    auto it = lines.find(key);
    return it == lines.end() ? file : file + ":" + std::to_string(it->second);
  }
};

// Reads a case file; throws UserError("FILE:LINE: ...").
CaseSpec read_case_file(const std::string& path);

// The most integration steps a run may ask for, checked before anything is allocated or run: a
// step of about 1 us per row of a small model, 1e9 steps are hours to days of computing, and a
// run of more is a mistake in a step or a duration (1e-300 s would never end).
constexpr double max_integration_steps = 1e9;
// What is wrong if a fixed step of `step` s over spec.duration is more than
// max_integration_steps (`what` names the step), else empty.
std::string step_count_problem(const CaseSpec& spec, double step, const std::string& what);
// The same as UserError("FILE:LINE: ..."), the line of `key` in spec.lines, else of 'duration'.
void check_step_count(const CaseSpec& spec, double step, const std::string& key, const std::string& what);

// The coordinate an [initial] entry sets ("q0" or "q0_dot", then rate = true), or -1.
int initial_target(const Model& model, const std::string& name, bool& rate);

// The model's initial state with the case's [initial] overrides (names checked by load_case_model).
void initial_state(const Model& model, const CaseSpec& spec, Eigen::VectorXd& q, Eigen::VectorXd& qd);

// Loads the case's model, applies its parameters, and checks every name against it.
Model load_case_model(const CaseSpec& spec);
// The same on a model already loaded (a copy of spec.model's), for many cases of one model.
Model configure_case_model(const CaseSpec& spec, Model model);

// The inputs of a case as a provider (functions of time only).
class TimeFunctionInputs : public InputProvider {
 public:
  TimeFunctionInputs(const Model& model, const CaseSpec& spec);
  void evaluate(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::VectorXd& u) override;

 private:
  std::vector<std::pair<int, TimeFunction>> functions_;
};

}  // namespace robomill
