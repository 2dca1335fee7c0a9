// `robomill stability` end to end on the paper's rigid robot with the y spring (a shipped model,
// nothing to compile). Reference: the library's own lobe of the same pose
// (machining::stability_poses + SDM critical_depth to 1e-9 m, an independent bisection) for the
// CSV; the refusals name the file and exit with 2.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "machining/robot_stability.hpp"
#include "test_support.hpp"

using namespace robomill;
namespace fs = std::filesystem;

namespace {
std::string source(const std::string& path) { return std::string(ROBOMILL_SOURCE_DIR) + "/" + path; }
std::string cli() { return std::string(ROBOMILL_CLI); }
}  // namespace

TEST_CASE("cli stability: lobes of the paper robot's pose and along its path", "[stability][cli]") {
  const fs::path dir = test::scratch_dir("stability_cli");
  const std::string spring = source("cases/paper/milling_spring_rigid.toml");
  const auto r = test::run_command(cli() + " stability " + spring +
                                   " --speeds 5000:7000:3 --depth-max 4e-3 --along-path 3 --out " + dir.string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("lobes") != std::string::npos);  // the timing line
  const test::CsvTable lobes = test::read_csv(dir / "lobes.csv");
  REQUIRE(lobes.rows.size() == 9);  // 3 poses x 3 speeds
  const test::CsvTable along = test::read_csv(dir / "along_path.csv");
  REQUIRE(along.rows.size() == 3);
  CHECK(along.number(0, "phi_start_deg") == Approx(0).margin(1e-9));  // up-milling, half immersion
  CHECK(along.number(0, "phi_exit_deg") == Approx(90).margin(1e-6));
  CHECK(along.number(2, "x_m") - along.number(0, "x_m") == Approx(0.005 * (5.25 - 0.05)).epsilon(1e-9));
  CHECK(fs::exists(dir / "stability.png"));
  CHECK(fs::exists(dir / "modes.csv"));

  // the first pose's lobe, recomputed in the library at each speed
  CaseSpec spec = read_case_file(spring);
  const machining::MachiningSpec ms = machining::read_machining(spring);
  machining::apply_to_case(ms, spec);
  const Model model = load_case_model(spec);
  const auto poses = machining::stability_poses(ms, spec, model, 3, {});
  milling::SdmWorkspace ws(poses[0].problem, {40});
  for (size_t i = 0; i < 3; ++i) {
    const double rpm = lobes.number(i, "spindle_speed_rpm");
    ws.set_speed(rpm * M_PI / 30);
    bool flip = false;
    const double a = milling::critical_depth(ws, 4e-3, 1e-9, &flip);
    INFO(rpm << " rpm");
    CHECK(lobes.number(i, "critical_depth_m") == Approx(a).margin(4e-7));  // the verb bisects to 1e-4 of 4 mm
    CHECK(lobes.text(i, "bifurcation") == (flip ? "flip" : "hopf"));
  }
  fs::remove_all(dir);
}

TEST_CASE("cli stability refuses what it cannot linearize", "[stability][cli]") {
  const fs::path dir = test::scratch_dir("stability_cli_refusals");
  auto run = [&](const std::string& args) { return test::run_command(cli() + " stability " + args + " --out " + (dir / "out").string()); };
  // no milling
  auto r = run(source("cases/paper/tracking_rigid.toml") + " --depth-max 1e-3");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("tracking_rigid.toml") != std::string::npos);
  CHECK(r.output.find("[milling]") != std::string::npos);
  // A case file edited (one text replaced) into the scratch directory, run.
  auto edited = [&](const std::string& from, const std::string& find, const std::string& with, const std::string& name) {
    std::string text = test::read_text(source(from));
    REQUIRE(text.find(find) != std::string::npos);
    text.replace(text.find(find), find.size(), with);
    const fs::path file = dir / name;
    std::ofstream(file) << text;
    return std::make_pair(file.string(), run(file.string() + " --depth-max 1e-3"));
  };
  // a helical tool
  auto [helix, h] = edited("cases/paper/milling_spring_rigid.toml", "helix_angle = 0.0", "helix_angle = 0.5", "helix.toml");
  CHECK(h.exit_code == 2);
  CHECK(h.output.find("helix") != std::string::npos);
  CHECK(h.output.find(helix + ":") != std::string::npos);
  // a tool axis off the workpiece's normal (the 6-axis arm's box tilted by 0.1 rad)
  auto [tilted, t] = edited("cases/robot6/line_rigid.toml", "rpy = [0.0, 0.0, 0.0]", "rpy = [0.1, 0.0, 0.0]", "tilted.toml");
  CHECK(t.exit_code == 2);
  CHECK(t.output.find("tool axis") != std::string::npos);
  // bad options
  const std::string spring = source("cases/paper/milling_spring_rigid.toml");
  CHECK(run(spring + " --depth-max -1").exit_code == 2);
  CHECK(run(spring + " --depth-max 1e-3 --speeds 8000:4000:3").exit_code == 2);
  CHECK(run(spring + " --depth-max 1e-3 --method zoa").exit_code == 2);
  CHECK(run(spring + " --depth-max 1e-3 --controller pid").exit_code == 2);
  CHECK(!fs::exists(dir / "out" / "lobes.csv"));  // nothing written
  fs::remove_all(dir);
}
