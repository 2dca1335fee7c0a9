// tools/paper_report.py on small run directories: its numbers come from the run files.
#include <catch2/catch.hpp>
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/model.hpp"
#include "core/registry.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

TEST_CASE("the paper report computes the force amplitude ratio from the runs' time series", "[tools][report]") {
  // Reference: analytic. Two spring runs whose force is |F| = A |sin(pi t / T)|, T one spindle
  // revolution (8000 rpm), A = 1 N (rigid) and 1.15 N (flexible): the peak per revolution is A,
  // so the report must give +15 % for Fig. 19; the y error (a constant 3e-9 m) is its largest (the
  // bars of a magnitude escaped in a table cell).
  const fs::path dir = robomill::test::scratch_dir("paper_report");
  const fs::path cases = dir / "cases";
  fs::create_directories(cases);
  std::ofstream(cases / "milling_spring_rigid.toml")
      << "[parameters]\nKr = 9e8\n[trajectory]\nvelocity = [0.005, 0.0]\n"
         "[milling]\nspindle_speed_rpm = 8000.0\n[milling.tool]\ndiameter = 0.01\n";
  std::ofstream(cases / "tracking_rigid.toml") << "[controller]\nstart_time = 0.05\n";
  const double period = 60.0 / 8000, step = period / 30;
  for (const auto& [links, amplitude] : {std::pair<std::string, double>{"rigid", 1.0}, {"flexible", 1.15}}) {
    const fs::path run = dir / ("milling_spring_" + links);
    fs::create_directories(run);
    std::ofstream csv(run / "timeseries.csv");
    csv << "t,tcp_x,tcp_y,tcp_ref_x,tcp_ref_y,Fx,Fy,Fz,cut_x,chip_thickness_max\n";
    for (int k = 0; k <= 3 * 8000 / 60 * 30; ++k) {  // 3 s
      const double t = k * step, f = amplitude * std::abs(std::sin(M_PI * t / period));
      char row[300];
      std::snprintf(row, sizeof row, "%.12g,%.12g,%.12g,%.12g,0,%.12g,%.12g,0,%.12g,%g\n", t, 1.2 + 0.005 * t, 3e-9,
                    1.2 + 0.005 * t, 0.6 * f, -0.8 * f, -0.01 + 0.005 * t, t > 1.05 ? 1e-5 : 0.0);
      csv << row;
    }
    std::ofstream(run / "summary.json") << "{\"status\": \"complete\"}\n";
  }
  const auto r = robomill::test::run_command(std::string("'") + ROBOMILL_PYTHON + "' '" + ROBOMILL_SOURCE_DIR +
                                             "/tools/paper_report.py' '" + dir.string() + "' '" + cases.string() + "' -");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string report = robomill::test::read_text(dir / "report.md");
  INFO(report);
  CHECK(report.find("mean peak \\|F\\| per revolution rigid 1 N, flexible 1.15 N (+15 %)") != std::string::npos);
  CHECK(report.find("largest \\|y error\\| while cutting 3e-09 m") != std::string::npos);
  CHECK(report.find("same after some seconds | not run | not run | not run |") != std::string::npos);

  // Reference: the run files themselves. --check computes the report again from them: the report
  // as written passes; with one number changed (1.15 N -> 1.16 N) it fails and names the line.
  const std::string check = std::string("'") + ROBOMILL_PYTHON + "' '" + ROBOMILL_SOURCE_DIR + "/tools/paper_report.py' '" +
                            dir.string() + "' '" + cases.string() + "' - --check '" + (dir / "report.md").string() + "'";
  const auto same = robomill::test::run_command(check);
  INFO(same.output);
  CHECK(same.exit_code == 0);
  CHECK(same.output.find("every line matches the run files") != std::string::npos);
  std::string tampered = report;
  const size_t at = tampered.find("flexible 1.15 N");
  REQUIRE(at != std::string::npos);
  tampered.replace(at, 15, "flexible 1.16 N");
  std::ofstream(dir / "report.md") << tampered;
  const auto differs = robomill::test::run_command(check);
  INFO(differs.output);
  CHECK(differs.exit_code == 1);
  const int line = static_cast<int>(std::count(tampered.begin(), tampered.begin() + at, '\n')) + 1;
  CHECK(differs.output.find("report.md: line " + std::to_string(line) + " differs from the run files") != std::string::npos);
  CHECK(differs.output.find("flexible 1.16 N") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("the paper report's lint finds a number typed into its text", "[tools][report]") {
  // Reference: the rule itself (every number in the report computed, quoted from the paper or a
  // reference). A sentence with a typed-in bandwidth fails; computed numbers, the paper's quotes
  // and references such as "Fig. 13" or "joints 0, 1, 2" pass.
  const std::string script =
      "import sys; sys.path.insert(0, sys.argv[1]); import paper_report as p\n"
      "ok = 'Fig. 13 at 8000 rpm: ' + p.fmt(0.128, 'Hz') + ' (joints 0, 1, 2), the paper\\'s 0.01 m'\n"
      "bad = 'the servo bandwidth is about 1 Hz (Fig. 11)'\n"
      "print('ok', p.lint(ok)); print('bad', p.lint(bad))\n";
  const fs::path dir = robomill::test::scratch_dir("paper_report_lint");
  std::ofstream(dir / "lint.py") << script;
  const auto r = robomill::test::run_command(std::string("'") + ROBOMILL_PYTHON + "' '" + (dir / "lint.py").string() +
                                             "' '" + ROBOMILL_SOURCE_DIR + "/tools'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("ok []") != std::string::npos);
  CHECK(r.output.find("bad [(1, '1')]") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("the paper report's joint time constants equal J Ra / (Km Kb) from the model's M", "[tools][report]") {
  // Reference: a second computation of M. The script reads M from `robomill inspect` (a fit over
  // six poses, solved for the paper's values); here M comes from the generated model in process:
  // tau_j = M_jj Ra / (Km Kb) at the initial pose, and the paper's 59.06 and 10.27 s at the poses
  // the report names.
  const fs::path dir = robomill::test::scratch_dir("paper_report_tau");
  const auto r = robomill::test::run_command(std::string("'") + ROBOMILL_PYTHON + "' '" + ROBOMILL_SOURCE_DIR +
                                             "/tools/paper_report.py' '" + dir.string() + "' '" + ROBOMILL_SOURCE_DIR +
                                             "/cases/paper' '" + ROBOMILL_CLI + "'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string report = robomill::test::read_text(dir / "report.md");
  INFO(report);
  const robomill::Model model = robomill::load_model("planar3r_rigid");
  robomill::Data data(model);
  const double scale = 0.17 / (0.77 * 0.77);  // Ra / (Km Kb), Appendix B
  auto taus = [&](const Eigen::VectorXd& q) {
    robomill::compute_dynamics(model, data, 0, q, Eigen::VectorXd::Zero(model.nq), Eigen::VectorXd::Zero(model.nu));
    return Eigen::Vector3d(data.mass_matrix.diagonal() * scale);
  };
  const Eigen::Vector3d at_rest = taus(model.initial_q);
  char row[100];
  std::snprintf(row, sizeof row, "| q0 | 59.06 | %.4g |", at_rest[0]);
  CHECK(report.find(row) != std::string::npos);
  std::snprintf(row, sizeof row, "| q1 | 10.27 | %.4g |", at_rest[1]);
  CHECK(report.find(row) != std::string::npos);
  // every pose the report gives: | q1 | q2 | ...
  size_t at = report.find("| q1 (rad) | q2 (rad) |");
  REQUIRE(at != std::string::npos);
  int poses = 0;
  for (at = report.find("\n| ", report.find("|---|", at)); at != std::string::npos && report.compare(at, 3, "\n| ") == 0;
       at = report.find('\n', at + 1)) {
    double q1 = 0, q2 = 0;
    if (std::sscanf(report.c_str() + at, "\n| %lf | %lf |", &q1, &q2) != 2) break;
    const Eigen::Vector3d tau = taus(Eigen::Vector3d(0.0, q1, q2));
    CHECK(tau[0] == Approx(59.06).epsilon(1e-3));  // q printed to 5 digits
    CHECK(tau[1] == Approx(10.27).epsilon(1e-3));
    ++poses;
  }
  CHECK(poses == 4);  // two q2 of opposite signs, two q1 each
  fs::remove_all(dir);
}
