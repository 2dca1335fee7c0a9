// A program that links robomill as a library: the model arm2r.toml is generated and compiled
// into it by robomill_add_model() (CMakeLists.txt). It evaluates M and f at a state, checks them
// against the closed form of a planar 2R arm with point masses, lets the arm fall for 2 s with
// robomill's integrator and checks that its energy stays. Exit 0 when everything holds.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/model.hpp"
#include "robomill_models/example_arm.h"
#include "simulate/case_file.hpp"
#include "simulate/simulation.hpp"

namespace {
// The last row of a timeseries.csv (t, q..., qd..., ...).
std::vector<double> last_row(const std::string& csv) {
  std::ifstream in(csv);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  std::vector<double> row;
  std::stringstream s(last);
  for (std::string cell; std::getline(s, cell, ',');) row.push_back(std::stod(cell));
  return row;
}
}  // namespace

int main(int argc, char** argv) try {
  using robomill::Data;
  using robomill::Model;
  const std::string out_dir = argc > 1 ? argv[1] : "arm_example_run";
  Model model = robomill::make_model(*robomill_model_example_arm());
  std::printf("model %s: %d coordinates, %d inputs, generator %s\n", model.name.c_str(), model.nq, model.nu,
              model.generator_version.c_str());

  // M and f at one state against the closed form (Spong, Robot Modeling and Control, 2R arm).
  const double L1 = 0.8, L2 = 0.5, m1 = 2.0, m2 = 1.2, g = 9.81;
  Eigen::VectorXd q(2), qd(2), u(2);
  q << 0.4, -1.1;
  qd << 0.7, 1.3;
  u << 2.0, -0.5;
  Data data(model);
  robomill::compute_dynamics(model, data, 0.0, q, qd, u);
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]), c1 = std::cos(q[0]), c12 = std::cos(q[0] + q[1]);
  Eigen::Matrix2d M;
  M << m1 * L1 * L1 + m2 * (L1 * L1 + L2 * L2 + 2 * L1 * L2 * c2), m2 * (L2 * L2 + L1 * L2 * c2),
      m2 * (L2 * L2 + L1 * L2 * c2), m2 * L2 * L2;
  const double h = m2 * L1 * L2 * s2;
  Eigen::Vector2d f(u[0] + h * (2 * qd[0] * qd[1] + qd[1] * qd[1]) - (m1 + m2) * g * L1 * c1 - m2 * g * L2 * c12,
                    u[1] - h * qd[0] * qd[0] - m2 * g * L2 * c12);
  const double m_error = (data.mass_matrix - M).norm(), f_error = (data.forces - f).norm();
  std::printf("M = [%.6f %.6f; %.6f %.6f], |M - closed form| = %.2e\n", data.mass_matrix(0, 0),
              data.mass_matrix(0, 1), data.mass_matrix(1, 0), data.mass_matrix(1, 1), m_error);
  std::printf("f = [%.6f %.6f], |f - closed form| = %.2e\n", data.forces[0], data.forces[1], f_error);

  // A simulation case run on the model compiled into this program.
  const robomill::CaseSpec spec = robomill::read_case_file(std::string(EXAMPLE_DIR) + "/swing.toml");
  const Model configured = robomill::configure_case_model(spec, model);
  const robomill::SimulationSummary summary = robomill::run_simulation(spec, configured, out_dir);
  std::printf("simulation: %s, %ld steps to t = %g s; %s/timeseries.csv\n", summary.status.c_str(), summary.steps,
              summary.end_time, out_dir.c_str());
  Eigen::VectorXd q0, qd0;
  robomill::initial_state(configured, spec, q0, qd0);
  robomill::compute_energy(configured, data, 0.0, q0, qd0);
  const double e0 = data.kinetic_energy + data.potential_energy;
  const std::vector<double> row = last_row(out_dir + "/timeseries.csv");
  const Eigen::Vector2d q_end(row[1], row[2]), qd_end(row[3], row[4]);
  robomill::compute_energy(configured, data, row[0], q_end, qd_end);
  const double e_end = data.kinetic_energy + data.potential_energy;
  std::printf("energy: %.9f J at t = 0, %.9f J at t = %g s (kinetic %.6f J)\n", e0, e_end, row[0],
              data.kinetic_energy);

  const bool ok = m_error < 1e-12 && f_error < 1e-12 && summary.status == "complete" &&
                  std::abs(e_end - e0) < 1e-4 * std::abs(e0) && data.kinetic_energy > 1.0;
  std::printf("%s\n", ok ? "all checks passed" : "CHECK FAILED");
  return ok ? 0 : 1;
} catch (const robomill::UserError& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return e.exit_code;
}
