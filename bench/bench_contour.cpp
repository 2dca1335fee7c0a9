// Path accuracy on the user's G-code pocket (issue 21): the contour error (the tool centre's
// distance from the programmed path while it cuts, summary.json's contour_error_*) on the lines
// and in the arcs of cases/robot6/pocket_al7075.toml as shipped (PI loops alone), with the
// inverse-dynamics feedforward, and with the feedforward and the force compensation
// (cases/robot6/pocket_al7075_accurate.toml). Counters in micrometres; README "Path accuracy".
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "machining/robot_machining.hpp"
#include "simulate/simulation.hpp"

using namespace robomill;

namespace {
void pocket(benchmark::State& state, std::string file, std::string feedforward) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "robomill_bench_contour";
  std::filesystem::create_directories(dir);
  const std::string source = std::string(ROBOMILL_SOURCE_DIR) + "/cases/robot6/";
  std::ifstream in(source + file);
  std::stringstream text;
  text << in.rdbuf();
  std::string body = text.str();
  if (!feedforward.empty()) body.insert(body.find('\n', body.find("[controller]")) + 1, "feedforward = \"" + feedforward + "\"\n");
  const std::string path = (dir / file).string();
  std::ofstream(path) << body;
  std::filesystem::copy_file(source + "pocket_al7075.nc", dir / "pocket_al7075.nc",
                             std::filesystem::copy_options::overwrite_existing);
  for (auto _ : state) {
    CaseSpec spec = read_case_file(path);
    const machining::MachiningSpec ms = machining::read_machining(spec.file);
    machining::apply_to_case(ms, spec);
    const Model model = load_case_model(spec);
    machining::RobotMachining job(ms, spec, model);
    const SimulationSummary s = run_simulation(spec, model, (dir / "out").string(), job.inputs(), &job);
    if (s.status != "complete") state.SkipWithError(s.message.c_str());
    for (const auto& [key, value] : job.summary_values())
      if (key.rfind("contour_error_", 0) == 0 && key.find("_steps") == std::string::npos)
        state.counters[key.substr(14, key.size() - 16) + "_um"] = value * 1e6;
    state.counters["wall_s"] = s.wall_seconds;
  }
  std::filesystem::remove_all(dir);
}

const int registered = [] {
  benchmark::RegisterBenchmark("pocket/pi_alone", pocket, std::string("pocket_al7075.toml"), std::string())
      ->Unit(benchmark::kSecond)->Iterations(1);
  benchmark::RegisterBenchmark("pocket/inverse_dynamics", pocket, std::string("pocket_al7075.toml"), std::string("inverse_dynamics"))
      ->Unit(benchmark::kSecond)->Iterations(1);
  benchmark::RegisterBenchmark("pocket/accurate", pocket, std::string("pocket_al7075_accurate.toml"), std::string())
      ->Unit(benchmark::kSecond)->Iterations(1);
  return 0;
}();
}  // namespace

BENCHMARK_MAIN();
