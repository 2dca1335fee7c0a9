// Nanoseconds per evaluation of the generated equations of motion (M + f) and of their Jacobians,
// for every shipped model. Run a Release build: build/bench_dynamics
#include <benchmark/benchmark.h>

#include "core/registry.hpp"

using namespace robomill;

namespace {
struct Fixture {
  explicit Fixture(const std::string& name) : model(load_model(name)), data(model) {
    q = model.initial_q.array() + 0.1;
    qd = Eigen::VectorXd::Constant(model.nq, 0.2);
    qdd = Eigen::VectorXd::Constant(model.nq, 0.3);
    u = Eigen::VectorXd::Constant(model.nu, 1.0);
  }
  Model model;
  Data data;
  Eigen::VectorXd q, qd, qdd, u;
};

void dynamics(benchmark::State& state, std::string name) {
  Fixture f(name);
  for (auto _ : state) {
    compute_dynamics(f.model, f.data, 0.0, f.q, f.qd, f.u);
    benchmark::DoNotOptimize(f.data.forces.data());
    benchmark::ClobberMemory();
  }
}
void jacobians(benchmark::State& state, std::string name) {
  Fixture f(name);
  for (auto _ : state) {
    compute_jacobians(f.model, f.data, 0.0, f.q, f.qd, f.qdd, f.u);
    benchmark::DoNotOptimize(f.data.dforces_dq.data());
    benchmark::ClobberMemory();
  }
}
void outputs(benchmark::State& state, std::string name) {
  Fixture f(name);
  for (auto _ : state) {
    compute_outputs(f.model, f.data, 0.0, f.q, f.qd);
    benchmark::DoNotOptimize(f.data.output_position.data());
    benchmark::ClobberMemory();
  }
}

const int registered = [] {
  for (const auto& name : shipped_model_names()) {
    benchmark::RegisterBenchmark(("dynamics/" + name).c_str(), dynamics, name);
    benchmark::RegisterBenchmark(("jacobians/" + name).c_str(), jacobians, name);
    benchmark::RegisterBenchmark(("outputs/" + name).c_str(), outputs, name);
  }
  return 0;
}();
}  // namespace

BENCHMARK_MAIN();
