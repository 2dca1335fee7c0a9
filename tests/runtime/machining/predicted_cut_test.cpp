// deflection_compensation = { force = "predicted" } on a whole robot run (machining/predicted_cut.cpp
// hands the case's cut to control/predicted_force.cpp): the joint-compliant pocket of
// cases/robot6/pocket_al7075_compliant.toml with the predicted force instead of the sensed one.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <map>

#include "machining/robot_machining.hpp"
#include "test_support.hpp"

using namespace robomill;
namespace fs = std::filesystem;

namespace {
struct Run {
  std::map<std::string, double> summary;
  Eigen::Vector3d error = Eigen::Vector3d::Zero(), shift = Eigen::Vector3d::Zero(), force = Eigen::Vector3d::Zero();
};

// The case with `deflection` as its deflection_compensation line; the means over the entry slot's
// steady part (t = 1.1-1.6 s: the tool's front fully in the box, 15 mm/s) of the tool's distance
// from its nominal set point, the shift and the cutting force.
Run run(const fs::path& dir, const std::string& deflection) {
  const std::string source = std::string(ROBOMILL_SOURCE_DIR) + "/cases/robot6/";
  fs::copy_file(source + "pocket_al7075_18000rpm.nc", dir / "pocket_al7075_18000rpm.nc", fs::copy_options::overwrite_existing);
  std::string body = test::read_text(source + "pocket_al7075_compliant.toml");
  const size_t at = body.find("deflection_compensation = true");
  REQUIRE(at != std::string::npos);
  body.replace(at, 30, deflection);
  std::ofstream(dir / "case.toml") << body;
  CaseSpec spec = read_case_file((dir / "case.toml").string());
  const machining::MachiningSpec ms = machining::read_machining(spec.file);
  machining::apply_to_case(ms, spec);
  const Model model = load_case_model(spec);
  machining::RobotMachining job(ms, spec, model);
  const fs::path out = dir / "out";
  REQUIRE(run_simulation(spec, model, out.string(), job.inputs(), &job).status == "complete");
  Run r;
  for (const auto& [key, value] : job.summary_values()) r.summary[key] = value;
  const test::CsvTable c = test::read_csv(out / "timeseries.csv");
  const bool shifted = deflection.find("true") != std::string::npos || deflection.find("{") != std::string::npos;
  int n = 0;
  for (size_t k = 0; k < c.rows.size(); ++k) {
    const double t = c.number(k, "t");
    if (t < 1.1 || t > 1.6) continue;
    r.error += Eigen::Vector3d(c.number(k, "tcp_x") - c.number(k, "tcp_ref_x"), c.number(k, "tcp_y") - c.number(k, "tcp_ref_y"),
                               c.number(k, "tcp_z") - c.number(k, "tcp_ref_z"));
    r.force += Eigen::Vector3d(c.number(k, "Fx"), c.number(k, "Fy"), c.number(k, "Fz"));
    if (shifted)
      r.shift += Eigen::Vector3d(c.number(k, "deflection_shift_x"), c.number(k, "deflection_shift_y"), c.number(k, "deflection_shift_z"));
    ++n;
  }
  REQUIRE(n > 1500);
  r.error /= n, r.shift /= n, r.force /= n;
  fs::remove_all(out);
  return r;
}
}  // namespace

TEST_CASE("the predicted force's deflection compensation holds the joint-compliant pocket", "[machining][predicted_force][compliant]") {
  // References: Altintas' closed-form mean slot force (eqs. 2.31-2.33: Fx = -N a c Krc/4 - N a Kre/pi,
  // Fy = N a c Ktc/4 + N a Kte/pi, 3 teeth, 1 mm, c = 15 mm/s / (300/s x 3) at 18000 rpm) for the
  // simulated force in the slot; the model's static compliance C (the shift is C F_predicted) against
  // the uncompensated run's mean deflection (a second method: statics against the dynamic run); and
  // issue 21's target (20 um RMS on the lines, 50 um in the arcs) for the whole run.
  const fs::path dir = test::scratch_dir("predicted_cut");
  const Run off = run(dir, "deflection_compensation = false");
  const Run on = run(dir, "deflection_compensation = { force = \"predicted\" }");
  const double N = 3, a = 1e-3, c = 15e-3 / (300.0 * 3);
  const Eigen::Vector2d book(-N * a * c * 168.8e6 / 4 - N * a * 30.8e3 / M_PI, N * a * c * 796e6 / 4 + N * a * 27.7e3 / M_PI);
  INFO("force " << on.force.transpose() << " N (book " << book.transpose() << "); uncompensated " << off.error.transpose() * 1e6
                << " um, C F_predicted " << on.shift.transpose() * 1e6 << " um, compensated " << on.error.transpose() * 1e6 << " um");
  CHECK(on.force.x() == Approx(book.x()).epsilon(0.03));
  CHECK(on.force.y() == Approx(book.y()).epsilon(0.03));
  // the shift is the deflection the run shows (measured within 1.2 %) ...
  CHECK(on.shift.norm() > 8e-5);  // m: the joint springs give way by about 110 um in the slot
  CHECK((off.error - on.shift).norm() < 0.05 * on.shift.norm());
  // ... and taking it off the set point leaves the force's own error, C (F - F_predicted), and the
  // slot's vibration about it: measured 0.2 % of the deflection
  CHECK(on.error.norm() < 0.05 * on.shift.norm());
  // the whole run: within the target (sensed: 9.6 and 14.9 um)
  CHECK(on.summary.at("chatter") == 0);
  CHECK(on.summary.at("contour_error_line_rms_m") <= 20e-6);
  CHECK(on.summary.at("contour_error_arc_rms_m") <= 50e-6);
  CHECK(on.summary.at("contour_error_line_rms_m") == Approx(12.6e-6).epsilon(0.1));  // as README quotes
  CHECK(on.summary.at("contour_error_arc_rms_m") == Approx(21.9e-6).epsilon(0.1));
  fs::remove_all(dir);
}
