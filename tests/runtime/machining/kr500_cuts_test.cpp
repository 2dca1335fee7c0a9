// The KUKA KR500's aluminium cuts (cases/kr500/, docs/kr500.md): a 20 mm 2-flute end mill at 7200
// rpm, 0.1 mm per tooth, ae 5 mm down-milling in Al 7075-T6, 1 mm deep (stable) and 6 mm deep
// (chatters), and a slot 3 mm deep (stable). The reference is the linearized closed loop's lobe along the path (`robomill
// stability --along-path 5`, SDM); each whole case is run in the time domain (the nonlinear model,
// its 1 kHz PIDs, the cut through the surface model) and its chatter verdict must agree with the
// lobe; the chattering run's vibration must be at the closed loop's mode the lobe's Hopf
// bifurcation belongs to (22.9 Hz, machining/robot_modes.hpp).
#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <complex>
#include <filesystem>
#include <string>

#include "machining/robot_lobes.hpp"
#include "machining/robot_machining.hpp"
#include "machining/robot_modes.hpp"
#include "simulate/simulation.hpp"
#include "test_support.hpp"

using namespace robomill;
namespace fs = std::filesystem;

namespace {

struct CutRun {
  double chatter = -1, confidence = 0, peak_force = 0;
  double dominant_hz = 0;  // the tool point's largest vibration (x, in the cut), 5-60 Hz
  bool complete = false;
};

CutRun run_cut(const std::string& file, const std::string& tag) {
  const fs::path dir = test::scratch_dir("kr500_" + tag);
  CaseSpec spec = read_case_file(file);
  const machining::MachiningSpec ms = machining::read_machining(file);
  machining::apply_to_case(ms, spec);
  const Model model = load_case_model(spec);
  machining::RobotMachining job(ms, spec, model);
  CutRun r;
  const SimulationSummary s = run_simulation(spec, model, dir.string(), job.inputs(), &job);
  r.complete = s.status == "complete";
  for (const auto& [key, value] : job.summary_values()) {
    if (key == "chatter") r.chatter = value;
    if (key == "chatter_confidence") r.confidence = value;
    if (key == "peak_cutting_force_N") r.peak_force = value;
  }
  // The tool point's deviation from its set point along x from 1.3 s on (the cut under way from 1.125 s): the
  // frequency of its largest Fourier component between 5 and 60 Hz (0.1 Hz steps, Hann window).
  const test::CsvTable c = test::read_csv(dir / "timeseries.csv");
  std::vector<double> t, e;
  for (size_t row = 0; row < c.rows.size(); ++row)
    if (c.number(row, "t") >= 1.3) t.push_back(c.number(row, "t")), e.push_back(c.number(row, "tcp_x") - c.number(row, "tcp_ref_x"));
  double mean = 0;
  for (double v : e) mean += v / double(e.size());
  double best = 0;
  for (double f = 5; f <= 60; f += 0.1) {
    std::complex<double> a = 0;
    for (size_t k = 0; k < e.size(); ++k) {
      const double w = 0.5 - 0.5 * std::cos(2 * M_PI * double(k) / double(e.size() - 1));
      a += w * (e[k] - mean) * std::polar(1.0, -2 * M_PI * f * t[k]);
    }
    if (std::abs(a) > best) best = std::abs(a), r.dominant_hz = f;
  }
  return r;
}

double lobe_at_speed(const std::string& file, double& highest, std::string& kind) {
  machining::RobotLobesSettings s;
  s.spindle_speed_rpm = {7200};
  s.depth_max = 0.02;
  s.along_path = 5;
  const machining::RobotLobes r = machining::robot_lobes(file, s);
  double lowest = INFINITY;
  highest = 0;
  for (size_t k = 0; k < r.poses.size(); ++k) {
    if (!r.poses[k].cutting) continue;
    lowest = std::min(lowest, r.at_speed[k].depth);
    highest = std::max(highest, r.at_speed[k].depth);
    kind = r.at_speed[k].kind;
  }
  return lowest;
}

}  // namespace

TEST_CASE("kr500 cuts: the time domain confirms the lobe along the path, stable at 1 mm and chatter at 6 mm",
          "[kr500][machining][chatter]") {
  const std::string dir = std::string(ROBOMILL_SOURCE_DIR) + "/cases/kr500/";
  // The lobe: the same for both cases (the same pose, tool and immersion), computed 3.80 mm at the
  // path's start to 3.94 mm at its end (72 mm along +x), a Hopf bifurcation.
  double highest = 0;
  std::string kind;
  const double lowest = lobe_at_speed(dir + "side_mill_al7075.toml", highest, kind);
  CHECK(kind == "hopf");
  CHECK(lowest == Approx(3.80e-3).margin(0.01e-3));
  CHECK(highest == Approx(3.94e-3).margin(0.01e-3));
  double highest_deep = 0;
  const double lowest_deep = lobe_at_speed(dir + "side_mill_deep_al7075.toml", highest_deep, kind);
  CHECK(lowest_deep == Approx(lowest).epsilon(1e-3));

  // Below the tooth frequency (240 Hz) the regenerative force acts as a damping: the limit at the
  // initial pose rises in proportion to the spindle speed (computed 3.26 mm at 6000 rpm, 4.36 mm
  // at 8400 rpm: 1.34 times for 1.4 times the speed), no lobes.
  {
    machining::RobotLobesSettings s;
    s.spindle_speed_rpm = {6000, 8400};
    s.depth_max = 0.01;
    const machining::RobotLobes r = machining::robot_lobes(dir + "side_mill_al7075.toml", s);
    CHECK(r.lobes[0][0].depth == Approx(3.26e-3).margin(0.01e-3));
    CHECK(r.lobes[0][1].depth == Approx(4.36e-3).margin(0.01e-3));
  }

  // Along the 0.5 m reach pass (cases/kr500/reach_pass_al7075.toml, the main job's 6 poses) the
  // limit falls from 3.80 mm to 3.27 mm at 0.42 m (the last pose has left the box).
  {
    machining::RobotLobesSettings s;
    s.spindle_speed_rpm = {7200};
    s.depth_max = 0.01;
    s.along_path = 6;
    const machining::RobotLobes r = machining::robot_lobes(dir + "reach_pass_al7075.toml", s);
    REQUIRE(r.poses.size() == 6);
    CHECK(r.at_speed[0].depth == Approx(3.80e-3).margin(0.01e-3));
    CHECK(r.at_speed[4].depth == Approx(3.27e-3).margin(0.01e-3));
    CHECK(r.at_speed[4].kind == "hopf");
    CHECK_FALSE(r.poses[5].cutting);
  }

  // Stable: 1 mm, a quarter of the lobe. Peak force of a real cut's class (computed 109 N; the
  // book's coefficients give 97 N of tangential force at the 0.087 mm thickest chip).
  const CutRun stable = run_cut(dir + "side_mill_al7075.toml", "stable");
  REQUIRE(stable.complete);
  CHECK(1e-3 < lowest);
  CHECK(stable.chatter == 0);
  CHECK(stable.confidence > 0.9);
  CHECK(stable.peak_force == Approx(109.2).margin(1));

  // A slot 3 mm deep: no limit below 15 mm along the path (in the slot the same term damps; a flip
  // lobe at 15.7 mm at the path's start to 15.5 mm at its end, computed), and the time domain is
  // stable.
  double highest_slot = 0;
  std::string kind_slot;
  const double lowest_slot = lobe_at_speed(dir + "slot_al7075.toml", highest_slot, kind_slot);
  CHECK(lowest_slot > 15e-3);
  CHECK(lowest_slot == Approx(15.48e-3).margin(0.02e-3));
  CHECK(highest_slot == Approx(15.69e-3).margin(0.02e-3));
  CHECK(kind_slot == "flip");
  const CutRun slot = run_cut(dir + "slot_al7075.toml", "slot");
  REQUIRE(slot.complete);
  CHECK(slot.chatter == 0);
  CHECK(slot.confidence > 0.9);
  CHECK(slot.peak_force == Approx(369).margin(3));  // N, computed

  // Chatter: 6 mm, 1.5 times the lobe at its highest; the vibration at the closed loop's third
  // mode (22.9 Hz, mostly along x, the feed), one of the arm's low-frequency modes.
  const CutRun deep = run_cut(dir + "side_mill_deep_al7075.toml", "deep");
  REQUIRE(deep.complete);
  CHECK(6e-3 > 1.5 * highest_deep);
  CHECK(deep.chatter == 1);
  CHECK(deep.confidence > 0.9);
  const machining::RobotModes m = machining::robot_modes(dir + "side_mill_deep_al7075.toml", 0, {});
  const double mode3 = machining::first_structural_modes(m.poses[0].loop, 3).at(2).frequency_hz;
  INFO("chatter at " << deep.dominant_hz << " Hz, closed-loop mode 3 at " << mode3 << " Hz");
  CHECK(deep.dominant_hz == Approx(mode3).epsilon(0.1));
}
