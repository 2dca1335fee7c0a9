#include "control/equilibrium.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "../machining/loaded_case.hpp"
#include "core/error.hpp"
#include "core/registry.hpp"
#include "test_support.hpp"

using namespace robomill;
namespace fs = std::filesystem;

namespace {
std::vector<int> indices(const Model& model, const char* prefix, bool inputs) {
  std::vector<int> out;
  for (int i = 1; i <= 6; ++i)
    out.push_back(inputs ? model.input_index(prefix + std::to_string(i)) : model.coordinate_index(prefix + std::to_string(i)));
  return out;
}
double parameter(const Model& model, const std::string& name) { return model.parameter_values[model.parameter_index(name)]; }

// The largest distance of the tcp from its first row while t < t_end (m).
double tool_motion(const test::CsvTable& c, double t_end) {
  double worst = 0;
  const Eigen::Vector3d p0(c.number(0, "tcp_x"), c.number(0, "tcp_y"), c.number(0, "tcp_z"));
  for (size_t r = 0; r < c.rows.size() && c.number(r, "t") < t_end; ++r)
    worst = std::max(worst, (Eigen::Vector3d(c.number(r, "tcp_x"), c.number(r, "tcp_y"), c.number(r, "tcp_z")) - p0).norm());
  return worst;
}

test::CsvTable run_case(const std::string& file, const fs::path& dir) {
  test::LoadedCase lc = test::load_case(file);
  machining::RobotMachining job(lc.machining, lc.spec, lc.model);
  const SimulationSummary s = run_simulation(lc.spec, lc.model, dir.string(), job.inputs(), &job);
  REQUIRE(s.status == "complete");
  return test::read_csv(dir / "timeseries.csv");
}
}  // namespace

TEST_CASE("a joint-compliant arm's static motor angles wind each spring by K^-1 times its gravity torque",
          "[control][equilibrium]") {
  // Reference: statics by energy, not by the f the solver uses. With the link angles held, the
  // link equations read k_i (th_i - q_i) = dV_g/dq_i, the gravity torque as the gradient of the
  // generated potential energy at th = q (central differences; the springs' energy has no slope
  // there), and each geared DC motor holds its spring at zero speed with U_i = Ra tau_i / (N_i Km).
  for (const char* name : {"m20ia_joint_compliant", "kr500_joint_compliant"}) {
    INFO(name);
    const Model model = load_model(name);
    Eigen::VectorXd q = model.initial_q;
    const std::vector<int> links = indices(model, "q", false), motors = indices(model, "th", false);
    const std::vector<int> U = indices(model, "U", true);
    Eigen::VectorXd pose(6);
    pose << 0.3, 0.2, 0.4, -0.5, 0.8, 0.6;  // away from the shipped pose: every joint loaded
    for (int i = 0; i < 6; ++i) q[links[i]] = q[motors[i]] = pose[i];
    const control::Equilibrium e =
        control::solve_equilibrium(model, q, Eigen::VectorXd::Zero(model.nu), links, U);
    Data data(model);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nq);
    double largest = 0;
    for (int i = 0; i < 6; ++i) {
      const double h = 1e-6;
      Eigen::VectorXd qp = q, qm = q;
      qp[links[i]] += h;
      qm[links[i]] -= h;
      compute_energy(model, data, 0, qp, zero);
      const double vp = data.potential_energy;
      compute_energy(model, data, 0, qm, zero);
      const double tau = (vp - data.potential_energy) / (2 * h);
      const double k = parameter(model, "k" + std::to_string(i + 1));
      CHECK(e.q[links[i]] == pose[i]);  // held
      CHECK(e.q[motors[i]] - pose[i] == Approx(tau / k).epsilon(1e-6).margin(1e-13));
      const bool main = i < 3;
      const double N = parameter(model, "N" + std::to_string(i + 1));
      const double Km = parameter(model, main ? "Km_main" : "Km_wrist"), Ra = parameter(model, main ? "Ra_main" : "Ra_wrist");
      CHECK(e.u[U[i]] == Approx(Ra * tau / (N * Km)).epsilon(1e-6).margin(1e-9));
      largest = std::max(largest, std::abs(tau / k));
    }
    CHECK(largest > 1e-5);  // rad: the springs did wind (the check above is not vacuous)
  }
}

TEST_CASE("a clamped beam under a tip force settles at F L^3 / (3 E I)", "[control][equilibrium]") {
  // Reference: Euler-Bernoulli statics (the cubic element is exact for a tip load); a small force
  // keeps the co-rotational beam linear. Nothing is held: every coordinate is solved.
  const Model model = load_model("cantilever_beam");
  Eigen::VectorXd u = Eigen::VectorXd::Zero(model.nu);
  const double F = 100;  // N
  u[model.input_index("Fz")] = F;
  const control::Equilibrium e = control::solve_equilibrium(model, model.initial_q, u, {}, {});
  Data data(model);
  compute_outputs(model, data, 0, e.q, Eigen::VectorXd::Zero(model.nq));
  const double L = parameter(model, "L"), E = parameter(model, "E"), I = parameter(model, "Iyy");
  CHECK(data.output_position(2, 0) == Approx(F * L * L * L / (3 * E * I)).epsilon(1e-4));
}

TEST_CASE("a coordinate nothing holds makes the statics singular, named", "[control][equilibrium]") {
  // Reference: the definition. The rigid planar robot's joints turn freely without a controller
  // (no spring, no gravity moment in its plane): at rest they are in a neutral equilibrium, but
  // with a motor voltage on nothing balances its torque.
  const Model model = load_model("planar3r_rigid");
  Eigen::VectorXd u = Eigen::VectorXd::Zero(model.nu);
  CHECK(control::solve_equilibrium(model, model.initial_q, u, {}, {}).iterations == 0);
  u[model.input_index("U0")] = 1;  // V
  CHECK_THROWS_WITH(control::solve_equilibrium(model, model.initial_q, u, {}, {}),
                    Catch::Contains("are singular: coordinate") && Catch::Contains("has no static stiffness"));
}

TEST_CASE("the joint-compliant 6-axis contour starts at rest", "[control][equilibrium][robot6]") {
  // Reference: statics. cases/robot6/contour_compliant.toml (equilibrium = true): before its motion
  // starts at 0.5 s the tool moves less than 1 um; the same case started with unwound springs
  // (equilibrium = false) swings by about a millimetre, which the equilibrium takes away.
  const fs::path dir = test::scratch_dir("equilibrium_contour");
  const std::string file = test::source("cases/robot6/contour_compliant.toml");
  std::string text = test::read_text(file);
  REQUIRE(text.find("equilibrium = true") != std::string::npos);
  const test::CsvTable at_rest = run_case(file, dir / "rest");
  CHECK(tool_motion(at_rest, 0.5) < 1e-6);
  text.replace(text.find("equilibrium = true"), 18, "equilibrium = false");
  std::ofstream(dir / "unwound.toml") << text;
  fs::copy_file(test::source("cases/robot6/pocket_corner.nc"), dir / "pocket_corner.nc");
  const test::CsvTable unwound = run_case((dir / "unwound.toml").string(), dir / "unwound");
  CHECK(tool_motion(unwound, 0.5) > 5e-4);
}

TEST_CASE("the KR500 held by its drives starts at rest", "[control][equilibrium]") {
  // Reference: statics. models/kr500_joint_compliant.toml held at its initial link angles by PI
  // loops on its motor angles (kp = 30 Kb N, a 30 rad/s loop as the M-20iA cases, ki = 5 kp) with
  // gravity compensation, 0.5 s: with equilibrium = true the tool
  // moves less than 1 um; without it the links (7-558 kg) drop on their unwound springs.
  const fs::path dir = test::scratch_dir("equilibrium_kr500");
  const std::string body = R"(model = "kr500_joint_compliant"
duration = 0.5
output_step = 1e-3
[initial]
equilibrium = EQ
[controller]
sample_rate = 1000.0
start_time = 0.0
joints = ["q1", "q2", "q3", "q4", "q5", "q6"]
feedback = ["th1", "th2", "th3", "th4", "th5", "th6"]
actuators = ["U1", "U2", "U3", "U4", "U5", "U6"]
kp = [14250.0, 14250.0, 13110.0, 6000.0, 6000.0, 4500.0]
ki = [71250.0, 71250.0, 65550.0, 30000.0, 30000.0, 22500.0]
kd = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
gravity_compensation = true
[trajectory]
velocity = [0.0, 0.0, 0.0]
[integrator]
method = "generalized-alpha"
step = 2.5e-4
rho_infinity = 0.8
)";
  double motion[2];
  for (int k = 0; k < 2; ++k) {
    std::string text = body;
    text.replace(text.find("EQ"), 2, k == 0 ? "true" : "false");
    std::ofstream(dir / "case.toml") << text;
    motion[k] = tool_motion(run_case((dir / "case.toml").string(), dir / ("out" + std::to_string(k))), 0.5);
  }
  CHECK(motion[0] < 1e-6);
  CHECK(motion[1] > 1e-4);
}

TEST_CASE("equilibrium = true is refused where it cannot hold", "[control][equilibrium]") {
  // Reference: the rules on bad input: FILE:LINE and what is wrong, before anything runs.
  const fs::path dir = test::scratch_dir("equilibrium_refused");
  auto refused = [&](const std::string& text) {
    std::ofstream(dir / "case.toml") << text;
    try {
      test::load_case((dir / "case.toml").string());
    } catch (const UserError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  CHECK_THAT(refused("model = \"planar3r_rigid\"\n[initial]\nequilibrium = true\n[inputs]\nU0 = 1.0\n"),
             Catch::Contains("case.toml:3: [initial] equilibrium = true: equilibrium: the statics of model planar3r_rigid are singular"));
  CHECK_THAT(refused("model = \"pendulum\"\n[initial]\nequilibrium = 1\n"),
             Catch::Contains("case.toml:3: 'equilibrium' must be true or false"));
  CHECK_THAT(refused("model = \"pendulum\"\n[initial]\nequilibrium = true\ntheta_dot = 0.5\n"),
             Catch::Contains("case.toml:4: 'theta_dot' is not zero, but [initial] equilibrium = true starts the run at rest"));
}
