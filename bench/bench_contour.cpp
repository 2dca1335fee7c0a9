// Path accuracy on the user's G-code pocket (issue 21): the contour error (the tool centre's
// distance from the programmed path while it cuts, summary.json's contour_error_*) on the lines
// and in the arcs of cases/robot6/pocket_al7075.toml as shipped (PI loops alone), with the
// inverse-dynamics feedforward, and with the feedforward and the force compensation
// (cases/robot6/pocket_al7075_accurate.toml); and on the joint-compliant arm
// (cases/robot6/pocket_al7075_compliant.toml) step by step from the rigid arm's accurate
// controller at 6000 rpm to the case as shipped: 18000 rpm, 0.2 m/s^2, then the controller's terms
// one by one, and the case with the predicted force instead of the sensed one for the
// deflection compensation. Counters in micrometres; README "Path accuracy".
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "machining/robot_machining.hpp"
#include "simulate/simulation.hpp"

using namespace robomill;

namespace {
// `edits`: (text, replacement) pairs applied to the case file in turn (an empty replacement
// removes the line that holds the text).
using Edits = std::vector<std::pair<std::string, std::string>>;

void pocket(benchmark::State& state, std::string file, std::string feedforward, Edits edits) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "robomill_bench_contour";
  std::filesystem::create_directories(dir);
  const std::string source = std::string(ROBOMILL_SOURCE_DIR) + "/cases/robot6/";
  std::ifstream in(source + file);
  std::stringstream text;
  text << in.rdbuf();
  std::string body = text.str();
  if (!feedforward.empty()) body.insert(body.find('\n', body.find("[controller]")) + 1, "feedforward = \"" + feedforward + "\"\n");
  for (const auto& [from, to] : edits) {
    const size_t at = body.find(from);
    if (at == std::string::npos) {
      state.SkipWithError(("no '" + from + "' in " + file).c_str());
      return;
    }
    if (to.empty()) body.erase(body.rfind('\n', at) + 1, body.find('\n', at) - body.rfind('\n', at));
    else body.replace(at, from.size(), to);
  }
  const std::string path = (dir / file).string();
  std::ofstream(path) << body;
  for (const char* nc : {"pocket_al7075.nc", "pocket_al7075_18000rpm.nc"})
    std::filesystem::copy_file(source + nc, dir / nc, std::filesystem::copy_options::overwrite_existing);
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
    for (const auto& [key, value] : job.summary_values())
      if (key == "chatter") state.counters["chatter"] = value;
    state.counters["wall_s"] = s.wall_seconds;
  }
  std::filesystem::remove_all(dir);
}

const int registered = [] {
  benchmark::RegisterBenchmark("pocket/pi_alone", pocket, std::string("pocket_al7075.toml"), std::string(), Edits{})
      ->Unit(benchmark::kSecond)->Iterations(1);
  benchmark::RegisterBenchmark("pocket/inverse_dynamics", pocket, std::string("pocket_al7075.toml"), std::string("inverse_dynamics"), Edits{})
      ->Unit(benchmark::kSecond)->Iterations(1);
  benchmark::RegisterBenchmark("pocket/accurate", pocket, std::string("pocket_al7075_accurate.toml"), std::string(), Edits{})
      ->Unit(benchmark::kSecond)->Iterations(1);
  const std::string compliant = "pocket_al7075_compliant.toml";
  const std::pair<std::string, std::string> slow = {"toolpath = \"pocket_al7075_18000rpm.nc\"", "toolpath = \"pocket_al7075.nc\""},
                                            stock_acceleration = {"acceleration = 0.2", ""},
                                            no_feedforward = {"feedforward = \"inverse_dynamics\"", ""},
                                            no_deflection = {"deflection_compensation = true", ""},
                                            no_force = {"force_compensation = {", ""};
  const std::vector<std::pair<std::string, Edits>> rows = {
      {"compliant/6000rpm_0.5mps2_all", {slow, stock_acceleration}},
      {"compliant/18000rpm_0.5mps2_all", {stock_acceleration}},
      {"compliant/18000rpm_pi_alone", {no_feedforward, no_deflection, no_force}},
      {"compliant/18000rpm_inverse_dynamics", {no_deflection, no_force}},
      {"compliant/18000rpm_id_deflection", {no_force}},
      {"compliant/shipped", {}},
      {"compliant/predicted_force", {{"deflection_compensation = true", "deflection_compensation = { force = \"predicted\" }"}}},
  };
  for (const auto& [name, edits] : rows)
    benchmark::RegisterBenchmark(name.c_str(), pocket, compliant, std::string(), edits)->Unit(benchmark::kSecond)->Iterations(1);
  return 0;
}();
}  // namespace

BENCHMARK_MAIN();
