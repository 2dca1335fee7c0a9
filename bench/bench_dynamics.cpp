// Nanoseconds per evaluation of the generated equations of motion (M + f) and of their Jacobians,
// for every shipped model. Run a Release build: build/bench_dynamics
// For the models above 8 coordinates (tangent-code Jacobians) the same model file is also
// generated with central-difference Jacobians (what models above 100 coordinates get) and
// compiled on the first run (cached): jacobians_by_differences/NAME, the cost the generator's
// choice by size weighs against the tangent code's exactness and compile time.
// dynamics_and_jacobians/NAME: the three at one state through the fused entry point.
// mass_times_acceleration/NAME: M qdd and f, the Newton residual's terms (without M where it can).
#include <benchmark/benchmark.h>

#include <memory>

#include "core/registry.hpp"
#include "loader.hpp"

using namespace robomill;

namespace {
struct Fixture {
  explicit Fixture(const std::string& name) : Fixture(load_model(name)) {}
  explicit Fixture(Model m) : model(std::move(m)), data(model) {
    q = model.initial_q.array() + 0.1;
    qd = Eigen::VectorXd::Constant(model.nq, 0.2);
    qdd = Eigen::VectorXd::Constant(model.nq, 0.3);
    u = Eigen::VectorXd::Constant(model.nu, 1.0);
  }
  Model model;
  Data data;
  Eigen::VectorXd q, qd, qdd, u;
};

// Times `evaluate(f)` on the fixture; `result` is what the compiler must not drop.
template <class Evaluate>
void time_evaluation(benchmark::State& state, Fixture& f, Evaluate evaluate, const double* result) {
  for (auto _ : state) {
    evaluate(f);
    benchmark::DoNotOptimize(result);
    benchmark::ClobberMemory();
  }
}

void dynamics(benchmark::State& state, std::string name) {
  Fixture f(name);
  time_evaluation(state, f, [](Fixture& x) { compute_dynamics(x.model, x.data, 0.0, x.q, x.qd, x.u); },
                  f.data.forces.data());
}
// The Newton residual's terms, M qdd and f, without M where the model has that entry.
void mass_times_acceleration(benchmark::State& state, std::string name) {
  Fixture f(name);
  time_evaluation(
      state, f, [](Fixture& x) { compute_mass_times_acceleration(x.model, x.data, 0.0, x.q, x.qd, x.qdd, x.u); },
      f.data.mass_times_acceleration.data());
}
void jacobians(benchmark::State& state, std::string name) {
  Fixture f(name);
  time_evaluation(state, f, [](Fixture& x) { compute_jacobians(x.model, x.data, 0.0, x.q, x.qd, x.qdd, x.u); },
                  f.data.dforces_dq.data());
}
// M, f and the Jacobians at one state: the fused entry point (one kinematics pass) where the model
// has it; against dynamics/NAME + jacobians/NAME, what it saves.
void dynamics_and_jacobians(benchmark::State& state, std::string name) {
  Fixture f(name);
  time_evaluation(
      state, f, [](Fixture& x) { compute_dynamics_and_jacobians(x.model, x.data, 0.0, x.q, x.qd, x.qdd, x.u); },
      f.data.dforces_dq.data());
}
void jacobians_by_differences(benchmark::State& state, std::string name) {
  CompileOptions options;
  options.jacobians = gen::JacobianMethod::differences;
  const auto compiled = compile_model_file(std::string(ROBOMILL_SOURCE_DIR) + "/models/" + name + ".toml", false, options);
  Fixture f(load_model_library(compiled.library));
  time_evaluation(state, f, [](Fixture& x) { compute_jacobians(x.model, x.data, 0.0, x.q, x.qd, x.qdd, x.u); },
                  f.data.dforces_dq.data());
}
void outputs(benchmark::State& state, std::string name) {
  Fixture f(name);
  time_evaluation(state, f, [](Fixture& x) { compute_outputs(x.model, x.data, 0.0, x.q, x.qd); },
                  f.data.output_position.data());
}

const int registered = [] {
  for (const auto& name : shipped_model_names()) {
    benchmark::RegisterBenchmark(("dynamics/" + name).c_str(), dynamics, name);
    benchmark::RegisterBenchmark(("mass_times_acceleration/" + name).c_str(), mass_times_acceleration, name);
    benchmark::RegisterBenchmark(("jacobians/" + name).c_str(), jacobians, name);
    benchmark::RegisterBenchmark(("dynamics_and_jacobians/" + name).c_str(), dynamics_and_jacobians, name);
    if (load_model(name).nq > gen::tangent_jacobian_threshold)
      benchmark::RegisterBenchmark(("jacobians_by_differences/" + name).c_str(), jacobians_by_differences, name);
    benchmark::RegisterBenchmark(("outputs/" + name).c_str(), outputs, name);
  }
  return 0;
}();
}  // namespace

BENCHMARK_MAIN();
