#include "milling/mill_run.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
#include "core/files.hpp"
#include "milling/case_file.hpp"
#include "milling/simulation.hpp"

namespace robomill::milling {

MillRunStatus mill_case_file(const std::string& case_file, const std::string& out, bool no_clobber,
                             const std::atomic<bool>* stop) {
  namespace fs = std::filesystem;
  MillingCase c = read_milling_case(case_file);
  MillingScenario sc = mill_scenario(c);
  prepare_run_directory(out, no_clobber);  // only now that the whole input is checked
  MillingResult r;
  try {
    r = run_milling(sc, true, {}, stop);
  } catch (const UserError&) {
    std::error_code ec;
    if (fs::is_empty(out, ec)) fs::remove(out, ec);  // refused before a row: nothing left behind
    throw;
  }
  MillRunStatus s;
  s.status = r.interrupted ? "interrupted" : r.integration_failure.empty() ? "complete" : "incomplete";
  s.message = r.integration_failure;
  s.verdict = r.verdict.chatter ? "chatter" : "stable";
  s.kind = r.verdict.kind;
  s.metric = r.verdict.metric;
  s.end_time = r.t.empty() ? 0.0 : r.t.back();
  std::ostringstream ts;
  ts.precision(10);
  ts << "t_s,tool_x_m,tool_y_m,deflection_x_m,deflection_y_m,Fx_N,Fy_N,Fz_N\n";
  for (size_t i = 0; i < r.t.size(); ++i)
    ts << r.t[i] << ',' << r.centre[i].x() << ',' << r.centre[i].y() << ',' << r.deflection[i].x()
       << ',' << r.deflection[i].y() << ',' << r.force[i].x() << ',' << r.force[i].y() << ','
       << r.force[i].z() << '\n';
  write_file_atomically((fs::path(out) / "timeseries.csv").string(), ts.str());
  nlohmann::json j;
  j["case"] = case_file;
  j["verdict"] = s.verdict;
  j["kind"] = r.verdict.kind;
  j["metric"] = r.verdict.metric;
  j["growth"] = r.verdict.growth;
  j["multiplier"] = r.verdict.multiplier;  // NaN (written null): samples on the noise floor
  j["spread_m"] = r.verdict.spread;
  j["period_two_ratio"] = r.verdict.period_two;
  j["nonharmonic_fraction"] = r.verdict.nonharmonic;
  j["confidence"] = r.verdict.confidence;  // milling/chatter.hpp
  j["step_s"] = r.step;
  j["steps_per_tooth_period"] = r.steps_per_tooth_period;
  j["steps"] = r.t.empty() ? 0 : r.t.size() - 1;
  j["failed_surface_updates"] = r.failed_erasures;
  if (!r.integration_failure.empty()) j["integration_failure"] = r.integration_failure;
  j["status"] = s.status;
  j["stock"] = sc.dexel ? "dexel" : "layered";
  j["removed_volume_m3"] = r.workpiece->removed_volume();
  r.workpiece->write_outputs(out);  // surface.csv, or stock.stl and stock_height.csv
  write_file_atomically((fs::path(out) / "summary.json").string(), j.dump(2) + "\n");  // last: the run is whole
  return s;
}

}  // namespace robomill::milling
