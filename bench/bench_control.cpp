// The controller's cost per sample and the 6-axis machining cases' real-time factor. Run a
// Release build: build/bench_control
//   ik/<model>: one warm-started numerical IK solve per controller sample, the set point moving
//     5 mm/s at 100 Hz (50 um per sample), as in cases/robot6/;
//   gravity/<model>: one gravity-compensation solve at a new set point;
//   case/<file>: a whole cases/robot6/ run; counter real_time_factor = simulated s / wall s.
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>

#include "control/gravity_compensation.hpp"
#include "control/numerical_ik.hpp"
#include "core/registry.hpp"
#include "machining/robot_machining.hpp"

using namespace robomill;
using namespace robomill::control;

namespace {
struct Arm {
  Model model;
  NumericalIkSettings s;
  explicit Arm(const std::string& name) : model(load_model(name)) {
    const int n = name == "planar3r_rigid" ? 3 : 6;
    for (int j = 0; j < n; ++j) s.joints.push_back(j);
    s.task = n == 3 ? std::vector<int>{0, 1, 5} : std::vector<int>{0, 1, 2, 3, 4, 5};
    s.frame = model.output_index("tcp");
    s.rest = model.initial_q;
  }
};

void ik(benchmark::State& state, std::string name) {
  Arm arm(name);
  NumericalIk solver(arm.model, arm.s);
  Eigen::VectorXd q = arm.model.initial_q.head(arm.s.joints.size());
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  solver.pose(0, q, p, R);
  long iterations = 0, solves = 0;
  for (auto _ : state) {
    p.x() += 5e-5;  // 5 mm/s at 100 Hz
    if (solver.solve(0, p, R, q) != IkStatus::converged) state.SkipWithError("IK failed");
    iterations += solver.iterations();
    ++solves;
    if (p.x() > 1.3) p.x() -= 0.2;  // stay in reach: jump back (a cold start now and then)
  }
  state.counters["newton_iterations"] = double(iterations) / double(solves);
}

void gravity(benchmark::State& state, std::string name) {
  Arm arm(name);
  std::vector<int> inputs;
  for (int i = 1; i <= 6; ++i) inputs.push_back(arm.model.input_index("U" + std::to_string(i)));
  GravityCompensation g(arm.model, arm.s.joints, inputs, arm.model.initial_q);
  Eigen::VectorXd q = arm.model.initial_q.head(6), U(6);
  for (auto _ : state) {
    q[1] += 1e-5;
    if (!g.solve(0, q, U)) state.SkipWithError("gravity compensation failed");
    benchmark::DoNotOptimize(U.data());
  }
}

void machining_case(benchmark::State& state, std::string file) {
  const std::string path = std::string(ROBOMILL_SOURCE_DIR) + "/cases/robot6/" + file;
  const std::string out = (std::filesystem::temp_directory_path() / "robomill_bench_control").string();
  double simulated = 0, wall = 0;
  for (auto _ : state) {
    CaseSpec spec = read_case_file(path);
    const machining::MachiningSpec ms = machining::read_machining(spec.file);
    machining::apply_to_case(ms, spec);  // as robomill simulate: the program's duration, the equilibrium
    const Model model = load_case_model(spec);
    machining::RobotMachining job(ms, spec, model);
    const auto start = std::chrono::steady_clock::now();
    const SimulationSummary s = run_simulation(spec, model, out, job.inputs(), &job);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    simulated += s.end_time;
  }
  state.counters["real_time_factor"] = simulated / wall;
  std::filesystem::remove_all(out);
}

const int registered = [] {
  for (const char* name : {"planar3r_rigid", "m20ia_rigid", "m20ia_joint_compliant"})
    benchmark::RegisterBenchmark((std::string("ik/") + name).c_str(), ik, std::string(name));
  for (const char* name : {"m20ia_rigid", "m20ia_joint_compliant"})
    benchmark::RegisterBenchmark((std::string("gravity/") + name).c_str(), gravity, std::string(name));
  for (const char* file : {"line_rigid.toml", "line_compliant.toml", "contour_rigid.toml", "contour_compliant.toml"})
    benchmark::RegisterBenchmark((std::string("case/") + file).c_str(), machining_case, std::string(file))
        ->Unit(benchmark::kSecond)
        ->Iterations(1);
  return 0;
}();
}  // namespace

BENCHMARK_MAIN();
