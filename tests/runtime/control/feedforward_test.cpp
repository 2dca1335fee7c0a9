#include "control/feedforward.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "../machining/loaded_case.hpp"
#include "core/error.hpp"
#include "core/registry.hpp"
#include "test_support.hpp"

using namespace robomill;
using namespace robomill::control;
namespace fs = std::filesystem;

namespace {
test::CsvTable run_case(const std::string& file, const fs::path& dir) {
  test::LoadedCase lc = test::load_case(file);
  machining::RobotMachining job(lc.machining, lc.spec, lc.model);
  const SimulationSummary s = run_simulation(lc.spec, lc.model, dir.string(), job.inputs(), &job);
  REQUIRE(s.status == "complete");
  return test::read_csv(dir / "timeseries.csv");
}
std::string with_feedforward(std::string text, const std::string& kind) {
  const size_t at = text.find("[controller]");
  REQUIRE(at != std::string::npos);
  return text.insert(text.find('\n', at) + 1, "feedforward = \"" + kind + "\"\n");
}
}  // namespace

TEST_CASE("the feedforward of a geared DC motor is its law at the set point's motion", "[control][feedforward]") {
  // Reference: seed Eqs. 7-8 by hand. For the rigid 6-axis arm's joint i, N Km (U - Kb N qd)/Ra is
  // the motor's torque: velocity feedforward U = Kb N qd; acceleration adds Ra/(N Km) (M qdd)_i;
  // the inverse dynamics is Ra/(N Km) (M qdd - f(q, qd, 0))_i with f at U = 0 (gravity, Coriolis,
  // back-EMF), each from the generated M and f evaluated here, not by the feedforward's solve.
  const Model model = load_model("m20ia_rigid");
  std::vector<int> joints, inputs;
  for (int i = 1; i <= 6; ++i) {
    joints.push_back(model.coordinate_index("q" + std::to_string(i)));
    inputs.push_back(model.input_index("U" + std::to_string(i)));
  }
  Eigen::VectorXd q(6), qd(6), qdd(6), out(6);
  q << 0.3, 0.2, 0.4, -0.5, 0.8, 0.6;
  qd << 0.1, -0.2, 0.15, 0.3, -0.25, 0.4;
  qdd << 1.0, 0.5, -0.7, 2.0, -1.5, 0.8;
  auto p = [&](const std::string& name) { return model.parameter_values[model.parameter_index(name)]; };
  Data data(model);
  Eigen::VectorXd u0 = Eigen::VectorXd::Zero(model.nu);
  compute_dynamics(model, data, 0, q, qd, u0);
  const Eigen::VectorXd f0 = data.forces, Mqdd = data.mass_matrix * qdd;
  for (FeedforwardKind kind : {FeedforwardKind::velocity, FeedforwardKind::acceleration, FeedforwardKind::inverse_dynamics}) {
    InputFeedforward ff(model, kind, joints, {}, inputs, model.initial_q);
    REQUIRE(ff.compute(0, q, qd, qdd, out));
    for (int i = 0; i < 6; ++i) {
      const bool main = i < 3;
      const double N = p("N" + std::to_string(i + 1)), Km = p(main ? "Km_main" : "Km_wrist"),
                   Kb = p(main ? "Kb_main" : "Kb_wrist"), Ra = p(main ? "Ra_main" : "Ra_wrist");
      double expected = Kb * N * qd[i];
      if (kind == FeedforwardKind::acceleration) expected += Ra / (N * Km) * Mqdd[i];
      if (kind == FeedforwardKind::inverse_dynamics) expected = Ra / (N * Km) * (Mqdd[i] - f0[i]);
      INFO("kind " << int(kind) << " joint " << i);
      CHECK(out[i] == Approx(expected).epsilon(1e-9).margin(1e-9));
    }
  }
}

TEST_CASE("velocity feedforward takes away the type-1 loop's ramp error", "[control][feedforward]") {
  // Reference: the analytic type-1 loop. The paper's rigid robot with PD joint loops (Appendix C
  // gains, ki = 0, 100 Hz) on direct-drive DC motors, f = Km (U - Kb qd)/Ra, follows a line at
  // 1 mm/s with the steady ramp error e = Kb qd / kp per joint (velocity constant kp/Kb; the
  // derivative of a steady error is zero), at the samples once the start has died out (60 s, from
  // 40 s on). Within 6 %: joint 0, on the smallest gain, also holds the arm's Coriolis torque
  // (4.5 % of its error, which the inverse dynamics takes away). The velocity feedforward
  // U = Kb qd leaves that share only; the inverse dynamics leaves less than 0.1 %.
  const fs::path dir = test::scratch_dir("feedforward_ramp");
  std::string body = test::read_text(test::source("cases/paper/tracking_rigid.toml"));
  body.replace(body.find("ki = [0.79, 0.13, 1.29]"), 23, "ki = [0.0, 0.0, 0.0]");
  body.replace(body.find("duration = 5.25"), 15, "duration = 60.0");
  body.replace(body.find("velocity = [0.005, 0.0]"), 23, "velocity = [0.001, 0.0]");
  double error[3] = {0, 0, 0};
  const char* kinds[3] = {"none", "velocity", "inverse_dynamics"};
  for (int k = 0; k < 3; ++k) {
    std::ofstream(dir / "case.toml") << with_feedforward(body, kinds[k]);
    const test::CsvTable c = run_case((dir / "case.toml").string(), dir / kinds[k]);
    // the rows at the samples (every other one: 0.005 s rows, 100 Hz from 0.05 s), where the
    // set point is the one just taken and the discrete loop's error is the analytic one
    std::vector<size_t> at;
    for (size_t r = 0; r < c.rows.size(); ++r) {
      const double n = (c.number(r, "t") - 0.05) / 0.01;
      if (n >= 0 && std::abs(n - std::round(n)) < 1e-6) at.push_back(r);
    }
    double worst = 0, fewest = 1e300;
    for (size_t i = 1; i + 1 < at.size(); ++i) {
      const size_t r = at[i];
      if (c.number(r, "t") < 40.0) continue;
      for (int j = 0; j < 3; ++j) {
        const std::string qj = "q" + std::to_string(j);
        const double e = c.number(r, qj + "_ref") - c.number(r, qj);
        const double rate = (c.number(at[i + 1], qj + "_ref") - c.number(at[i - 1], qj + "_ref")) /
                            (c.number(at[i + 1], "t") - c.number(at[i - 1], "t"));
        const double kp = j == 0 ? 19.62 : j == 1 ? 5.45 : 2.18, Kb = 0.77;
        REQUIRE(std::abs(rate) > 5e-4);  // rad/s: every joint moves
        const double ratio = e / (Kb * rate / kp);
        worst = std::max(worst, std::abs(k == 0 ? ratio - 1 : ratio));
        fewest = std::min(fewest, ratio);
      }
    }
    INFO(kinds[k]);
    if (k == 0) CHECK(fewest > 0.9);  // the ramp error is there
    error[k] = worst;
  }
  CHECK(error[0] < 0.06);
  CHECK(error[1] < 0.06);
  CHECK(error[2] < 1e-3);
}

TEST_CASE("inverse-dynamics feedforward makes the 6-axis arm's tracking error orders smaller", "[control][feedforward][robot6]") {
  // Reference: the model's own inverse dynamics. On the rigid arm (cases/robot6/contour_rigid.toml,
  // PI loops at 100 Hz with gravity compensation, the G-code corner milled) the feedforward that
  // solves the generated M and f along the set point leaves the PIDs the zero-order hold's
  // residue and the cut: the tool's 3-D distance from its set point falls by more than an order
  // (270 um to 7 um; what is left is the 100 Hz hold over the exact stops' acceleration steps).
  const fs::path dir = test::scratch_dir("feedforward_contour");
  const std::string body = test::read_text(test::source("cases/robot6/contour_rigid.toml"));
  fs::copy_file(test::source("cases/robot6/pocket_corner.nc"), dir / "pocket_corner.nc");
  double worst[2] = {0, 0};
  const char* kinds[2] = {"none", "inverse_dynamics"};
  for (int k = 0; k < 2; ++k) {
    std::ofstream(dir / "case.toml") << with_feedforward(body, kinds[k]);
    const test::CsvTable c = run_case((dir / "case.toml").string(), dir / kinds[k]);
    for (size_t r = 0; r < c.rows.size(); ++r) {
      const Eigen::Vector3d e(c.number(r, "tcp_x") - c.number(r, "tcp_ref_x"), c.number(r, "tcp_y") - c.number(r, "tcp_ref_y"),
                              c.number(r, "tcp_z") - c.number(r, "tcp_ref_z"));
      worst[k] = std::max(worst[k], e.norm());
    }
  }
  INFO("none " << worst[0] << " m, inverse dynamics " << worst[1] << " m");
  CHECK(worst[0] > 1e-4);
  CHECK(worst[1] < 0.05 * worst[0]);
}

TEST_CASE("an unknown feedforward is refused at its line", "[control][feedforward]") {
  // Reference: the rules on bad input.
  const fs::path dir = test::scratch_dir("feedforward_refused");
  std::ofstream(dir / "case.toml") << with_feedforward(test::read_text(test::source("cases/paper/tracking_rigid.toml")), "jerk");
  CHECK_THROWS_WITH(test::load_case((dir / "case.toml").string()),
                    Catch::Contains("case.toml:") && Catch::Contains("'feedforward' must be \"none\", \"velocity\""));
}

TEST_CASE("deflection compensation puts the joint-compliant arm's deflected tool on the path", "[control][deflection][robot6]") {
  // Reference: statics against the dynamic run (a second method). cases/robot6/pocket_al7075.toml
  // on the joint-compliant arm (motor angles fed back, starting at rest): in the entry slot
  // (t = 1.0-1.4 s, about 50 N) the tool's mean distance from its set point is the static
  // deflection C F that the model's linearized compliance predicts for the sensed force (within
  // 10 %); with deflection_compensation = true the set point is shifted by it and the mean falls
  // below 5 % of it. (This cut chatters at about 85 Hz on the joint springs: the vibration about
  // the mean is the cut's, not the compensation's, and is left out by the mean.)
  const fs::path dir = test::scratch_dir("deflection_pocket");
  std::string body = test::read_text(test::source("cases/robot6/pocket_al7075.toml"));
  fs::copy_file(test::source("cases/robot6/pocket_al7075.nc"), dir / "pocket_al7075.nc");
  body.replace(body.find("model = \"m20ia_rigid\""), 21, "model = \"m20ia_joint_compliant\"");
  body += "\n[initial]\nequilibrium = true\n";
  const size_t joints = body.find("joints = [");
  body.insert(body.find('\n', joints) + 1, "feedback = [\"th1\", \"th2\", \"th3\", \"th4\", \"th5\", \"th6\"]\n");
  Eigen::Vector3d mean_error[2], mean_shift = Eigen::Vector3d::Zero();
  for (int k = 0; k < 2; ++k) {
    std::string text = body;
    if (k == 1) text.insert(text.find('\n', text.find("[controller]")) + 1, "deflection_compensation = true\n");
    std::ofstream(dir / "case.toml") << text;
    const test::CsvTable c = run_case((dir / "case.toml").string(), dir / ("out" + std::to_string(k)));
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), shift = Eigen::Vector3d::Zero();
    int n = 0;
    for (size_t r = 0; r < c.rows.size(); ++r) {
      const double t = c.number(r, "t");
      if (t < 1.0 || t > 1.4) continue;
      sum += Eigen::Vector3d(c.number(r, "tcp_x") - c.number(r, "tcp_ref_x"), c.number(r, "tcp_y") - c.number(r, "tcp_ref_y"),
                             c.number(r, "tcp_z") - c.number(r, "tcp_ref_z"));
      if (k == 1) shift += Eigen::Vector3d(c.number(r, "deflection_shift_x"), c.number(r, "deflection_shift_y"), c.number(r, "deflection_shift_z"));
      ++n;
    }
    REQUIRE(n > 1000);
    mean_error[k] = sum / n;
    if (k == 1) mean_shift = shift / n;
  }
  INFO("uncompensated " << mean_error[0].transpose() << " m, predicted " << mean_shift.transpose() << " m, compensated "
                        << mean_error[1].transpose() << " m");
  CHECK(mean_shift.norm() > 5e-5);  // m: the springs give way by tens of micrometres
  CHECK((mean_error[0] - mean_shift).norm() < 0.1 * mean_shift.norm());
  CHECK(mean_error[1].norm() < 0.05 * mean_shift.norm());
}

TEST_CASE("deflection compensation is refused on a rigid arm", "[control][deflection]") {
  // Reference: the definition: behind a rigid arm's servo-held joints nothing gives way.
  const fs::path dir = test::scratch_dir("deflection_refused");
  std::string body = test::read_text(test::source("cases/robot6/pocket_al7075.toml"));
  fs::copy_file(test::source("cases/robot6/pocket_al7075.nc"), dir / "pocket_al7075.nc");
  body.insert(body.find('\n', body.find("[controller]")) + 1, "deflection_compensation = true\n");
  std::ofstream(dir / "case.toml") << body;
  test::LoadedCase lc = test::load_case((dir / "case.toml").string());
  CHECK_THROWS_WITH(machining::RobotMachining(lc.machining, lc.spec, lc.model),
                    Catch::Contains("case.toml:") && Catch::Contains("has no compliance behind the controller's feedback coordinates"));
}
