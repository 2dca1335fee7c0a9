// `robomill simulate`: the CSV and summary a user gets, checked against the small-angle pendulum.
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "core/registry.hpp"
#include "simulate/simulation.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {
fs::path scratch(const std::string& tag) { return robomill::test::scratch_dir("sim_" + tag); }
std::string read(const fs::path& p) { return robomill::test::read_text(p); }
}  // namespace

// Reference: small oscillations of a pendulum, theta = theta0 cos(sqrt(g/L) t); at 0.02 rad the
// nonlinear frequency shift is theta0^2/16 = 2.5e-5 relative, far below the tolerance used.
TEST_CASE("simulate writes the pendulum's small oscillation", "[simulate]") {
  const fs::path dir = scratch("pendulum");
  std::ofstream(dir / "case.toml") << "model = \"pendulum\"\nduration = 2.0\noutput_step = 0.01\n"
                                      "[initial]\ntheta = 0.02\n[integrator]\nmethod = \"trapezoidal\"\nstep = 1e-4\n";
  const auto r = robomill::test::run_command(std::string(ROBOMILL_CLI) + " simulate " + (dir / "case.toml").string() +
                                             " --out " + (dir / "out").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  std::ifstream csv(dir / "out" / "timeseries.csv");
  std::string header;
  std::getline(csv, header);
  REQUIRE(header == "t,theta,theta_dot,bob_x,bob_y,bob_z,torque");
  const double omega = std::sqrt(9.81 / 1.0);
  int rows = 0;
  double worst = 0;
  for (std::string line; std::getline(csv, line); ++rows) {
    double t, theta;
    std::sscanf(line.c_str(), "%lf,%lf", &t, &theta);
    worst = std::max(worst, std::abs(theta - 0.02 * std::cos(omega * t)));
  }
  REQUIRE(rows == 201);
  REQUIRE(worst < 0.02 * 2e-3);
  const std::string summary = read(dir / "out" / "summary.json");
  REQUIRE(summary.find("\"status\": \"complete\"") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("a diverging simulation says so and keeps what it had", "[simulate]") {
  const fs::path dir = scratch("fail");
  // a spring far too stiff for a 0.5 s step with one Newton iteration: the step fails
  std::ofstream(dir / "case.toml") << "model = \"double_pendulum\"\nduration = 5.0\noutput_step = 0.5\n"
                                      "[integrator]\nstep = 0.5\nmax_iterations = 1\n";
  const auto r = robomill::test::run_command(std::string(ROBOMILL_CLI) + " simulate " + (dir / "case.toml").string() +
                                             " --out " + (dir / "out").string());
  REQUIRE(r.exit_code == 3);
  REQUIRE(r.output.find("simulation stopped early") != std::string::npos);
  const std::string summary = read(dir / "out" / "summary.json");
  REQUIRE(summary.find("\"status\": \"incomplete\"") != std::string::npos);
  REQUIRE(summary.find("Newton iteration did not converge") != std::string::npos);
  REQUIRE(fs::exists(dir / "out" / "timeseries.csv"));
  fs::remove_all(dir);
}

TEST_CASE("a bad case file names file and line, exits 2 and writes nothing", "[simulate]") {
  const fs::path dir = scratch("bad");
  std::ofstream(dir / "case.toml") << "model = \"pendulum\"\nduration = 1.0\n[integrator]\nmethod = \"euler\"\n";
  const auto r = robomill::test::run_command(std::string(ROBOMILL_CLI) + " simulate " + (dir / "case.toml").string() +
                                             " --out " + (dir / "out").string());
  REQUIRE(r.exit_code == 2);
  REQUIRE(r.output.find("case.toml:4: unknown integrator 'euler'") != std::string::npos);
  REQUIRE_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

TEST_CASE("a run's time limit and a stop request end it cleanly, with the rows it computed", "[simulate]") {
  // Reference: a second path. The limits only end a run: the rows written before a timeout are
  // those of the same run without a limit, byte for byte, and summary.json counts them; a stop
  // requested before the start ends the run after its first step.
  const fs::path dir = scratch("limits");
  std::ofstream(dir / "long.toml") << "model = \"pendulum\"\nduration = 5000.0\noutput_step = 0.01\n"
                                      "[integrator]\nmethod = \"generalized-alpha\"\nstep = 2e-4\n";
  std::ofstream(dir / "short.toml") << "model = \"pendulum\"\nduration = 2.0\noutput_step = 0.01\n"
                                       "[integrator]\nmethod = \"generalized-alpha\"\nstep = 2e-4\n";
  const robomill::CaseSpec long_case = robomill::read_case_file((dir / "long.toml").string());
  const robomill::CaseSpec short_case = robomill::read_case_file((dir / "short.toml").string());
  const robomill::Model model = robomill::load_case_model(long_case);
  robomill::RunLimits limits;
  limits.wall_seconds = 0.6;  // long enough for 2 s of the pendulum under the sanitizers on a loaded machine
  const auto timed = robomill::run_simulation(long_case, model, (dir / "timed").string(), nullptr, nullptr, limits);
  CHECK(timed.status == "timeout");
  CHECK(timed.end_time > 2.0);  // 10,000 steps fit in 0.6 s on any machine this runs on
  CHECK(timed.end_time < 5000.0);
  CHECK(timed.wall_seconds == Approx(0.6).margin(0.3));
  const std::string summary = read(dir / "timed" / "summary.json");
  CHECK(summary.find("\"status\": \"timeout\"") != std::string::npos);
  CHECK(summary.find("\"run_timeout_s\": 0.6") != std::string::npos);
  CHECK(summary.find("\"rows\": " + std::to_string(timed.rows) + ",") != std::string::npos);
  const auto full = robomill::run_simulation(short_case, model, (dir / "full").string());
  REQUIRE(full.status == "complete");
  const std::string timed_rows = read(dir / "timed" / "timeseries.csv"), full_rows = read(dir / "full" / "timeseries.csv");
  CHECK(timed_rows.compare(0, full_rows.size(), full_rows) == 0);

  std::atomic<bool> stop{true};
  robomill::RunLimits stopped;
  stopped.stop = &stop;
  const auto s = robomill::run_simulation(long_case, model, (dir / "stopped").string(), nullptr, nullptr, stopped);
  CHECK(s.status == "interrupted");
  CHECK(s.steps == 1);
  CHECK(read(dir / "stopped" / "summary.json").find("\"status\": \"interrupted\"") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("frames.csv records every frame; its tool frame is the timeseries' tool point", "[simulate][replay]") {
  // Reference: a second path through the generated code. frames.csv comes from the model's
  // frames() (every frame's pose), timeseries.csv's tcp columns from outputs(); the tool frame's
  // rotation is checked against outputs() at the row's recorded state, and the beams' rest
  // lengths against the model's link lengths (one element per link).
  const fs::path dir = scratch("frames");
  std::ofstream(dir / "case.toml") << "model = \"planar3r_flexible\"\nduration = 0.02\noutput_step = 0.002\nframes = true\n"
                                      "[initial]\nq0 = 0.3\nq1 = -0.8\nq2 = 0.4\nq1_dot = 2.0\n"
                                      "[inputs]\nU0 = 40.0\n[integrator]\nstep = 2e-4\nrho_infinity = 0.8\n";
  const auto r = robomill::test::run_command(std::string(ROBOMILL_CLI) + " simulate " + (dir / "case.toml").string() +
                                             " --quiet --out " + (dir / "out").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto frames = robomill::test::read_csv(dir / "out" / "frames.csv");
  const auto series = robomill::test::read_csv(dir / "out" / "timeseries.csv");
  const robomill::Model model = robomill::load_model("planar3r_flexible");
  REQUIRE(model.nframes == 6);  // link1..3 and the three beams' end nodes (link1_end, link2_end, tcp)
  REQUIRE(frames.names.size() == 1 + 6 * 6);
  REQUIRE(frames.rows.size() == 11);
  REQUIRE(frames.rows.size() == series.rows.size());
  robomill::Data data(model);
  const int tcp = model.output_index("tcp");
  double worst_position = 0, worst_rotation = 0, deflection = 0;
  for (size_t row = 0; row < frames.rows.size(); ++row) {
    REQUIRE(frames.number(row, "t") == series.number(row, "t"));
    for (const char* axis : {"_x", "_y", "_z"})
      worst_position = std::max(worst_position, std::abs(frames.number(row, std::string("tcp") + axis) -
                                                         series.number(row, std::string("tcp") + axis)));
    Eigen::VectorXd q(model.nq), qd = Eigen::VectorXd::Zero(model.nq);
    for (int i = 0; i < model.nq; ++i) q[i] = series.number(row, model.coordinate_names[i]);
    robomill::compute_outputs(model, data, series.number(row, "t"), q, qd);
    const Eigen::AngleAxisd aa(data.output_rotation.block<3, 3>(0, 3 * tcp));
    const Eigen::Vector3d rv = aa.angle() * aa.axis();
    for (int i = 0; i < 3; ++i)
      worst_rotation = std::max(worst_rotation, std::abs(frames.number(row, std::string("tcp_r") + "xyz"[i]) - rv[i]));
    // the beam is deformed: link1_end is not at L1 along link1's x axis
    const double dx = frames.number(row, "link1_end_x") - frames.number(row, "link1_x");
    const double dy = frames.number(row, "link1_end_y") - frames.number(row, "link1_y");
    deflection = std::max(deflection, std::abs(std::hypot(dx, dy) - 1.0));
  }
  CHECK(worst_position < 1e-8);   // both printed with 10 significant digits, ~1.5 m
  CHECK(worst_rotation < 1e-7);   // q printed with 10 digits
  CHECK(deflection > 0);
  const std::string json = read(dir / "out" / "frames.json");
  CHECK(json.find("\"name\": \"tcp\",\n      \"parent\": \"link3\",\n      \"rest_length\": 0.15") != std::string::npos);
  CHECK(json.find("\"name\": \"link2\",\n      \"parent\": \"link1_end\",\n      \"rest_length\": 0.0") != std::string::npos);

  // frames = "binary": the same values as float64 rows in frames.bin (to the CSV's 10 digits)
  std::string text = read(dir / "case.toml");
  text.replace(text.find("frames = true"), 13, "frames = \"binary\"");
  std::ofstream(dir / "binary.toml") << text;
  const auto b = robomill::test::run_command(std::string(ROBOMILL_CLI) + " simulate " + (dir / "binary.toml").string() +
                                             " --quiet --out " + (dir / "bin").string());
  REQUIRE(b.exit_code == 0);
  CHECK(!fs::exists(dir / "bin" / "frames.csv"));
  CHECK(read(dir / "bin" / "frames.json").find("\"file\": \"frames.bin\"") != std::string::npos);
  std::ifstream bin(dir / "bin" / "frames.bin", std::ios::binary);
  std::vector<double> values((1 + 36) * 11);
  bin.read(reinterpret_cast<char*>(values.data()), std::streamsize(values.size() * sizeof(double)));
  REQUIRE(bin.gcount() == std::streamsize(values.size() * sizeof(double)));
  CHECK(bin.peek() == EOF);
  double worst_binary = 0;
  for (size_t row = 0; row < 11; ++row)
    for (size_t c = 0; c < 37; ++c)
      worst_binary = std::max(worst_binary, std::abs(values[37 * row + c] - frames.number(row, frames.names[c])));
  CHECK(worst_binary < 1e-8);
  fs::remove_all(dir);
}

TEST_CASE("'frames' in a case file must be true or false", "[simulate][replay]") {
  const fs::path dir = scratch("frames_bad");
  std::ofstream(dir / "case.toml") << "model = \"pendulum\"\nduration = 0.1\nframes = 1\n";
  const auto r = robomill::test::run_command(std::string(ROBOMILL_CLI) + " simulate " + (dir / "case.toml").string() +
                                             " --out " + (dir / "out").string());
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("case.toml:3: 'frames' must be true, false, \"csv\" or \"binary\"") != std::string::npos);
  CHECK(!fs::exists(dir / "out"));
  fs::remove_all(dir);
}
