// `robomill modes` and `robomill frf` end to end on the shipped pendulum (models/pendulum.toml:
// m = 1 kg, L = 1 m, g = 9.81 m/s², θ from −y). References: small-oscillation frequency
// √(g/L)/(2π), and the receptance of the bob along x at θ = 0, Hxx = L²/(m g L − ω² m L²)
// (a force Fx gives the torque L Fx; the bob moves L δθ), Hyy = 0.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include "test_support.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {
int run(const std::string& args, const fs::path& stdout_file) {
  const std::string cmd =
      std::string(ROBOMILL_CLI) + " " + args + " > '" + stdout_file.string() + "' 2>/dev/null";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
fs::path scratch(const std::string& name) {
  static const fs::path runs = robomill::test::scratch_dir("linear_cli");
  fs::path dir = runs / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}
std::vector<std::vector<double>> read_csv(const fs::path& file, std::string& header) {
  std::ifstream in(file);
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}
}  // namespace

TEST_CASE("cli modes: pendulum frequency as JSON", "[linear][cli]") {
  const fs::path dir = scratch("modes");
  REQUIRE(run("modes pendulum --q 0", dir / "out.json") == 0);
  std::ifstream in(dir / "out.json");
  const auto j = nlohmann::json::parse(in);
  REQUIRE(j["frequencies_hz"].size() == 1);
  CHECK(j["frequencies_hz"][0].get<double>() == Approx(std::sqrt(9.81) / (2 * M_PI)).epsilon(1e-12));
  // Mass-normalized: φ² m L² = 1.
  CHECK(j["mode_shapes"][0]["theta"].get<double>() == Approx(1.0).epsilon(1e-12));
  CHECK(j["residual_force"]["theta"].get<double>() == Approx(0).margin(1e-12));

  // Off equilibrium the residual is the gravity torque −m g L sin θ.
  REQUIRE(run("modes pendulum --q 0.3", dir / "out2.json") == 0);
  std::ifstream in2(dir / "out2.json");
  const auto j2 = nlohmann::json::parse(in2);
  CHECK(j2["residual_force"]["theta"].get<double>() == Approx(-9.81 * std::sin(0.3)).epsilon(1e-12));
  CHECK(j2["warnings"].size() == 1);
}

TEST_CASE("cli frf: pendulum receptance CSV", "[linear][cli]") {
  const fs::path dir = scratch("frf");
  REQUIRE(run("frf pendulum --frame bob --q 0 --freq 0:2:21 --out '" + (dir / "res").string() + "'",
              dir / "stdout.txt") == 0);
  std::string header;
  const auto rows = read_csv(dir / "res" / "frf.csv", header);
  CHECK(header == "frequency_hz,re_xx,im_xx,re_xy,im_xy,re_yx,im_yx,re_yy,im_yy,re_xz,im_xz,re_yz,im_yz,re_zx,im_zx,"
                  "re_zy,im_zy,re_zz,im_zz");
  REQUIRE(rows.size() == 21);
  for (const auto& r : rows) {
    REQUIRE(r.size() == 19);
    CHECK(r[17] == 0.0);  // the pendulum moves in its plane only: Hzz = 0
    const double w = 2 * M_PI * r[0];
    CHECK(r[1] == Approx(1.0 / (9.81 - w * w)).epsilon(1e-9));
    CHECK(r[2] == 0.0);
    CHECK(r[7] == 0.0);
  }
  CHECK(rows.back()[0] == Approx(2.0));
}

TEST_CASE("cli modes/frf: bad input exits with code 2", "[linear][cli]") {
  const fs::path dir = scratch("bad");
  CHECK(run("modes pendulum --clamp nope", dir / "o") == 2);
  CHECK(run("modes pendulum --clamp theta", dir / "o") == 2);
  CHECK(run("modes pendulum --q 0,1", dir / "o") == 2);
  CHECK(run("frf pendulum --frame nope --freq 0:1:2 --out '" + dir.string() + "'", dir / "o") == 2);
  CHECK(run("frf pendulum --frame bob --freq 5:1:3 --out '" + dir.string() + "'", dir / "o") == 2);
  CHECK(run("frf pendulum --frame bob --freq 1:2 --out '" + dir.string() + "'", dir / "o") == 2);
  CHECK(!fs::exists(dir / "frf.csv"));
}

TEST_CASE("cli frf: modal damping ratio and tool axes on the pendulum", "[linear][cli]") {
  // Reference: a 1-DOF oscillator of stiffness k with damping ratio zeta has, at its natural
  // frequency, H = -i / (2 zeta k); for the bob along x at theta = 0, k = m g / L = 9.81 N/m (the
  // undamped receptance above). In the tool frame's axes the receptance is R^T H R: same trace.
  const fs::path dir = scratch("frf_zeta");
  const double fn = std::sqrt(9.81) / (2 * M_PI);
  char grid[80];
  std::snprintf(grid, sizeof grid, "%.17g:%.17g:1", fn, fn);
  REQUIRE(run(std::string("frf pendulum --frame bob --q 0 --freq ") + grid + " --damping-ratio 0.05 --out '" +
                  (dir / "g").string() + "'", dir / "stdout.txt") == 0);
  REQUIRE(run(std::string("frf pendulum --frame bob --q 0 --freq ") + grid +
                  " --damping-ratio 0.05 --axes tool --out '" + (dir / "t").string() + "'", dir / "stdout.txt") == 0);
  std::string header;
  const auto g = read_csv(dir / "g" / "frf.csv", header);
  const auto t = read_csv(dir / "t" / "frf.csv", header);
  REQUIRE(g.size() == 1);
  REQUIRE(t.size() == 1);
  CHECK(g[0][1] == Approx(0).margin(1e-9));                        // re xx
  CHECK(g[0][2] == Approx(-1 / (2 * 0.05 * 9.81)).epsilon(1e-9));  // im xx
  const double trace_g = g[0][2] + g[0][8] + g[0][18], trace_t = t[0][2] + t[0][8] + t[0][18];
  CHECK(trace_t == Approx(trace_g).epsilon(1e-9));
  CHECK(run("frf pendulum --frame bob --freq 0:1:3 --damping-ratio 1.5 --out '" + (dir / "bad").string() + "'",
            dir / "stdout.txt") == 2);
  CHECK_FALSE(fs::exists(dir / "bad"));
  CHECK(run("frf pendulum --frame bob --freq 0:1:3 --axes wrist --out '" + (dir / "bad").string() + "'",
            dir / "stdout.txt") == 2);
  fs::remove_all(dir);
}

TEST_CASE("cli modes: each mode of the 6-axis arm in or out of the cutting plane", "[linear][cli]") {
  // Reference: geometry of models/m20ia_joint_compliant.toml at its initial pose (tool vertical):
  // the joint-1 spring turns the arm about the vertical, its mode moves the tool point
  // horizontally (in the cutting plane, normal to the tool axis), while the joint-2/3 springs let
  // the arm bob up and down (out of it); the fractions are in [0, 1], one entry per mode.
  const fs::path dir = scratch("modes_plane");
  REQUIRE(run("modes m20ia_joint_compliant --frame tcp --tool-axis z", dir / "modes.json") == 0);
  std::ifstream in(dir / "modes.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  REQUIRE(j["tool_point_modes"].size() == 12);
  CHECK(j["tool_axis_ground"][2].get<double>() == Approx(-1).margin(1e-9));
  int in_plane = 0, out_plane = 0;
  for (const auto& m : j["tool_point_modes"]) {
    const double f = m["cutting_plane_fraction"].get<double>();
    CHECK(f >= 0);
    CHECK(f <= 1 + 1e-12);
    in_plane += m["cutting_plane"] == "in";
    out_plane += m["cutting_plane"] == "out";
  }
  CHECK(in_plane >= 1);
  CHECK(out_plane >= 1);
  fs::remove_all(dir);
}

TEST_CASE("cli modes/frf: a robot case, clamped and closed loop, along its path (KR500)", "[linear][cli][kr500]") {
  // References: the tool-point stiffness of the model form (J K⁻¹ Jᵀ)⁻¹ with the motor sides
  // clamped equals the closed loop's (the PI loops hold the motor angles at rest), and the closed
  // loop's receptance at 0.01 Hz is that static compliance; the along-path files hold the library's
  // poses (tests/runtime/machining/robot_modes_test.cpp checks their numbers).
  const fs::path dir = scratch("kr500_case");
  const std::string side = std::string(ROBOMILL_SOURCE_DIR) + "/cases/kr500/side_mill_al7075.toml";
  REQUIRE(run("modes '" + side + "'", dir / "case.json") == 0);
  std::ifstream in(dir / "case.json");
  const auto j = nlohmann::json::parse(in);
  const auto& kl = j["closed_loop"]["tool_point_stiffness"];
  const auto& kc = j["clamped"]["tool_point_stiffness"];
  CHECK(kl["directional_n_per_um"][0].get<double>() == Approx(0.886).margin(0.001));
  CHECK(kl["directional_n_per_um"][1].get<double>() == Approx(0.732).margin(0.001));
  CHECK(kl["directional_n_per_um"][2].get<double>() == Approx(2.610).margin(0.001));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      CHECK(kl["matrix_n_per_um"][r][c].get<double>() == Approx(kc["matrix_n_per_um"][r][c].get<double>()).margin(1e-6));
  CHECK(j["clamped"]["frequencies_hz"][0].get<double>() == Approx(7.48).margin(0.01));
  CHECK(j["closed_loop"]["modes"][0]["frequency_hz"].get<double>() == Approx(7.30).margin(0.01));

  // The model form with the motor sides clamped, at the same static pose (the motors winding the
  // springs): the same stiffness matrix.
  std::string q;
  for (const char* name : {"q1", "q2", "q3", "q4", "q5", "q6", "th1", "th2", "th3", "th4", "th5", "th6"}) {
    char cell[40];
    std::snprintf(cell, sizeof cell, "%s%.17g", q.empty() ? "" : ",", j["q"][name].get<double>());
    q += cell;
  }
  REQUIRE(run("modes kr500_joint_compliant --clamp th1,th2,th3,th4,th5,th6 --frame tcp --q " + q, dir / "model.json") == 0);
  std::ifstream in_model(dir / "model.json");
  const auto jm = nlohmann::json::parse(in_model);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      CHECK(jm["tool_point_stiffness"]["matrix_n_per_um"][r][c].get<double>() ==
            Approx(kc["matrix_n_per_um"][r][c].get<double>()).margin(1e-6));

  // frf of the case: the closed loop; at 0.01 Hz its real part is the static compliance.
  REQUIRE(run("frf '" + side + "' --freq 0.01:40:400 --out '" + (dir / "frf").string() + "'", dir / "frf.txt") == 0);
  std::string header;
  const auto rows = read_csv(dir / "frf" / "frf.csv", header);
  REQUIRE(rows.size() == 400);
  // against the static compliance from the stiffness matrix (its inverse), to 0.1 %
  Eigen::Matrix3d K;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) K(r, c) = kl["matrix_n_per_um"][r][c].get<double>() * 1e6;
  const Eigen::Matrix3d C = K.inverse();
  CHECK(rows[0][1] == Approx(C(0, 0)).epsilon(1e-3));
  CHECK(rows[0][7] == Approx(C(1, 1)).epsilon(1e-3));
  CHECK(rows[0][17] == Approx(C(2, 2)).epsilon(1e-3));
  CHECK(fs::exists(dir / "frf" / "frf.png"));

  // Along the path: CSV, JSON and the plot.
  const std::string reach = std::string(ROBOMILL_SOURCE_DIR) + "/cases/kr500/reach_pass_al7075.toml";
  REQUIRE(run("modes '" + reach + "' --along-path 3 --out '" + (dir / "along").string() + "'", dir / "along.txt") == 0);
  const auto along = read_csv(dir / "along" / "modes_along_path.csv", header);
  REQUIRE(along.size() == 3);
  CHECK(header.rfind("pose,time_s,x_m,y_m,z_m,clamped_1_hz,clamped_2_hz,clamped_3_hz,loop_1_hz,loop_1_damping_ratio", 0) == 0);
  CHECK(along[0][5] == Approx(7.48).margin(0.01));
  CHECK(along[2][5] == Approx(10.25).margin(0.01));
  std::ifstream in_along(dir / "along" / "modes_along_path.json");
  const auto ja = nlohmann::json::parse(in_along);
  CHECK(ja["shift_percent"]["clamped"][0].get<double>() == Approx(100 * (along[2][5] - along[0][5]) / along[0][5]).epsilon(1e-9));
  CHECK(fs::exists(dir / "along" / "modes_along_path.png"));
}
