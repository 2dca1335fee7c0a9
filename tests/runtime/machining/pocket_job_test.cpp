// A user's whole job (cases/robot6/pocket_al7075.toml): a G-code pocket in Al 7075 with the book's
// coefficients, edge terms included, and the default settings, on the 6-axis arm. It must run to
// the end of its program at 40 and at 80 steps per revolution and give the book's slot forces.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <map>
#include <vector>

#include "machining/robot_lobes.hpp"
#include "machining/robot_machining.hpp"
#include "test_support.hpp"

using namespace robomill;
namespace fs = std::filesystem;

namespace {
double swept_area(const std::vector<Eigen::Vector2d>& path, double R);

struct PocketRun {
  SimulationSummary summary;
  Eigen::Vector3d slot_force = Eigen::Vector3d::Zero();  // mean over the entry slot's steady part, N
  double end_x = 0, end_y = 0;  // the last set point, mm, workpiece frame
  double removed = 0;           // m^3
  double swept = 0;             // m^2, the area within R of the tool centre's path
};

PocketRun run_pocket(int steps_per_revolution) {
  const fs::path dir = test::scratch_dir("pocket_" + std::to_string(steps_per_revolution));
  CaseSpec spec = read_case_file(std::string(ROBOMILL_SOURCE_DIR) + "/cases/robot6/pocket_al7075.toml");
  machining::MachiningSpec ms = machining::read_machining(spec.file);
  ms.milling->steps_per_revolution = steps_per_revolution;
  machining::apply_to_case(ms, spec);
  const Model model = load_case_model(spec);
  machining::RobotMachining job(ms, spec, model);
  PocketRun r;
  r.summary = run_simulation(spec, model, dir.string(), job.inputs(), &job);
  const test::CsvTable c = test::read_csv(dir / "timeseries.csv");
  const Eigen::Vector3d origin = ms.milling->pose_origin;  // the workpiece frame is a translation
  long n = 0;
  std::vector<Eigen::Vector2d> path;
  for (size_t row = 0; row < c.rows.size(); ++row) {
    if (row % 4 == 0) path.emplace_back(c.number(row, "cut_x"), c.number(row, "cut_y"));
    const double x = 1e3 * (c.number(row, "tcp_x") - origin.x()), y = 1e3 * (c.number(row, "tcp_y") - origin.y());
    // the entry slot along y = -20 mm, the tool whole in the material and at its feed (it
    // decelerates in the last 0.23 mm before X15)
    if (!(x > 3 && x < 13 && std::abs(y + 20) < 0.5)) continue;
    const Eigen::Vector3d F(c.number(row, "Fx"), c.number(row, "Fy"), c.number(row, "Fz"));
    r.slot_force += F, ++n;
  }
  REQUIRE(n > 500);
  r.swept = swept_area(path, 0.5 * ms.milling->tool.diameter);
  r.slot_force /= double(n);
  const size_t last = c.rows.size() - 1;
  r.end_x = 1e3 * (c.number(last, "tcp_ref_x") - origin.x());
  r.end_y = 1e3 * (c.number(last, "tcp_ref_y") - origin.y());
  for (const auto& [key, value] : job.summary_values())
    if (key == "removed_volume_m3") r.removed = value;
  fs::remove_all(dir);
  return r;
}
// Area (m^2) of the box's top face [0, 0.06] x [-0.04, 0] within R of the tool centres `path`
// (workpiece frame, m), on a 0.05 mm grid: the union of the tool's discs along the path it really
// took (the robot's path error widens the slot), the reference for the surface model's removal.
double swept_area(const std::vector<Eigen::Vector2d>& path, double R) {
  const double h = 5e-5;
  const int nx = int(0.06 / h), ny = int(0.04 / h);
  std::vector<char> cut(size_t(nx) * ny, 0);
  for (const Eigen::Vector2d& c : path) {
    const int i0 = std::max(0, int((c.x() - R) / h)), i1 = std::min(nx - 1, int((c.x() + R) / h) + 1);
    const int j0 = std::max(0, int((c.y() + 0.04 - R) / h)), j1 = std::min(ny - 1, int((c.y() + 0.04 + R) / h) + 1);
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j) {
        const double x = (i + 0.5) * h, y = -0.04 + (j + 0.5) * h;
        if ((x - c.x()) * (x - c.x()) + (y - c.y()) * (y - c.y()) <= R * R) cut[size_t(i) * ny + j] = 1;
      }
  }
  return double(std::count(cut.begin(), cut.end(), 1)) * h * h;
}
}  // namespace

TEST_CASE("a G-code pocket with the book's coefficients and default settings runs to its end with the book's slot forces",
          "[machining][robot6][pocket]") {
  // Reference: Altintas, Manufacturing Automation (2nd ed.), eq. 2.31-2.33: the mean forces of a
  // full slot (entry 0, exit pi) with N teeth, axial depth a and feed per tooth c, the edge
  // coefficients per unit axial depth, as the book identifies them:
  //   Fx = -N a c Krc / 4 - N a Kre / pi   (along the feed, +x)
  //   Fy =  N a c Ktc / 4 + N a Kte / pi   (normal to it; the tool turns clockwise seen from +z)
  //   Fz = N a c Kac / pi + N a Kae / 2    (axial, its sign set by the helix)
  const double N = 3, a = 1e-3, c = 15e-3 / (100.0 * 3);  // 15 mm/s at 6000 rpm, 3 teeth: 0.05 mm
  const double Ktc = 796e6, Krc = 168.8e6, Kac = 222e6, Kte = 27.7e3, Kre = 30.8e3, Kae = 1.8e3;
  const Eigen::Vector3d book(-N * a * c * Krc / 4 - N * a * Kre / M_PI, N * a * c * Ktc / 4 + N * a * Kte / M_PI,
                             N * a * c * Kac / M_PI + N * a * Kae / 2);
  const PocketRun coarse = run_pocket(40), fine = run_pocket(80);
  for (const PocketRun* r : {&coarse, &fine}) {
    INFO("status " << r->summary.status << ": " << r->summary.message);
    REQUIRE(r->summary.status == "complete");
    // the whole program ran: the last set point is the notch's end, X40 Y-5
    CHECK(r->end_x == Approx(40).margin(1e-4));
    CHECK(r->end_y == Approx(-5).margin(1e-4));
    CHECK(r->slot_force.x() == Approx(book.x()).epsilon(0.05));
    CHECK(r->slot_force.y() == Approx(book.y()).epsilon(0.05));
    CHECK(std::abs(r->slot_force.z()) == Approx(book.z()).epsilon(0.05));
    // the material removed: everything within R of the tool centre's path, 1 mm deep (geometry;
    // the tip holds its depth within 20 um, 2 % of it; the rows every 4 steps are 15 um apart)
    CHECK(r->removed == Approx(r->swept * 1e-3).epsilon(0.005));
  }
  for (int i = 0; i < 3; ++i) CHECK(coarse.slot_force[i] == Approx(fine.slot_force[i]).epsilon(0.02));
}

TEST_CASE("the pocket is held to the issue's path-accuracy target with feedforward and force compensation",
          "[machining][pocket][accuracy]") {
  // Reference: the figures README "Path accuracy" quotes (bench/bench_contour.cpp measures the
  // same runs) and issue 21's target, RMS contour error <= 20 um on the lines and <= 50 um in the
  // R5 arcs; the contour error itself is the tool centre's distance from the program's geometry
  // (Toolpath::distance, checked by hand in toolpath_test.cpp). The shipped pocket under its PI
  // loops alone lags by far more (137 um and 239 um RMS), which is what the other case removes.
  auto contour = [](const std::string& file) {
    CaseSpec spec = read_case_file(std::string(ROBOMILL_SOURCE_DIR) + "/cases/robot6/" + file);
    const machining::MachiningSpec ms = machining::read_machining(spec.file);
    machining::apply_to_case(ms, spec);
    const Model model = load_case_model(spec);
    machining::RobotMachining job(ms, spec, model);
    const fs::path dir = test::scratch_dir("pocket_accuracy");
    REQUIRE(run_simulation(spec, model, dir.string(), job.inputs(), &job).status == "complete");
    std::map<std::string, double> v;
    for (const auto& [key, value] : job.summary_values()) v[key] = value;
    fs::remove_all(dir);
    return v;
  };
  const auto pi = contour("pocket_al7075.toml");
  CHECK(pi.at("contour_error_line_rms_m") == Approx(137e-6).epsilon(0.05));
  CHECK(pi.at("contour_error_arc_rms_m") == Approx(239e-6).epsilon(0.05));
  CHECK(pi.at("contour_error_line_max_m") == Approx(499e-6).epsilon(0.05));
  CHECK(pi.at("contour_error_arc_max_m") == Approx(430e-6).epsilon(0.05));
  const auto held = contour("pocket_al7075_accurate.toml");
  CHECK(held.at("contour_error_line_steps") > 10000);  // 40 steps per revolution at 6000 rpm: 2.5 s of lines cut
  CHECK(held.at("contour_error_arc_steps") > 5000);
  CHECK(held.at("contour_error_line_rms_m") <= 20e-6);
  CHECK(held.at("contour_error_arc_rms_m") <= 50e-6);
  CHECK(held.at("contour_error_line_rms_m") < 0.5e-6);  // as README quotes: 0.2 um
  CHECK(held.at("contour_error_arc_rms_m") < 0.5e-6);
  CHECK(held.at("contour_error_line_max_m") < 5e-6);
  CHECK(held.at("contour_error_arc_max_m") < 5e-6);
}

namespace {
// The run of a case file (written to `dir`), its summary values and its time series.
std::map<std::string, double> run_pocket_case(const fs::path& file, const fs::path& out, test::CsvTable* rows = nullptr) {
  CaseSpec spec = read_case_file(file.string());
  const machining::MachiningSpec ms = machining::read_machining(spec.file);
  machining::apply_to_case(ms, spec);
  const Model model = load_case_model(spec);
  machining::RobotMachining job(ms, spec, model);
  REQUIRE(run_simulation(spec, model, out.string(), job.inputs(), &job).status == "complete");
  std::map<std::string, double> v;
  for (const auto& [key, value] : job.summary_values()) v[key] = value;
  if (rows) *rows = test::read_csv(out / "timeseries.csv");
  return v;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}
}  // namespace

TEST_CASE("the joint-compliant arm's pocket: chatter at 6000 rpm as its lobes say, held to the target at 18000 rpm",
          "[machining][pocket][accuracy][compliant]") {
  // References: the linearized closed loop's lobes (robomill stability, a second method) for the
  // verdicts, its closed-loop wrist modes (82.8 and 83.8 Hz, robomill modes) for the chatter
  // frequency, and issue 21's target (RMS contour error <= 20 um on the lines, <= 50 um in the R5
  // arcs) with the figures README "Path accuracy" quotes (bench/bench_contour.cpp) for the whole run
  // of cases/robot6/pocket_al7075_compliant.toml.
  const fs::path dir = test::scratch_dir("pocket_compliant");
  const std::string source = std::string(ROBOMILL_SOURCE_DIR) + "/cases/robot6/";
  for (const char* nc : {"pocket_al7075.nc", "pocket_al7075_18000rpm.nc"})
    fs::copy_file(source + nc, dir / nc, fs::copy_options::overwrite_existing);
  const std::string body = test::read_text(source + "pocket_al7075_compliant.toml");
  // the lobes (straight teeth: the verb's model) at the case's two speeds, along the path
  std::ofstream(dir / "straight.toml") << replaced(body, "helix_angle = 0.5235987755982988", "helix_angle = 0.0");
  machining::RobotLobesSettings ls;
  ls.spindle_speed_rpm = {6000, 18000};
  ls.depth_max = 0.005;
  ls.along_path = 3;
  const machining::RobotLobes lobes = machining::robot_lobes((dir / "straight.toml").string(), ls);
  for (size_t k = 0; k < lobes.poses.size(); ++k) {
    REQUIRE(lobes.poses[k].cutting);
    CHECK(lobes.lobes[k][0].depth == Approx(0.29e-3).epsilon(0.02));  // computed 0.291-0.294 mm
    CHECK(lobes.lobes[k][1].depth == Approx(2.37e-3).epsilon(0.02));  // computed 2.363-2.369 mm
  }
  // 6000 rpm (the program as the user wrote it, the rest of the case as shipped): 1 mm is 3.4 times
  // the lobe: chatter, on the wrist modes
  std::ofstream(dir / "slow.toml") << replaced(body, "toolpath = \"pocket_al7075_18000rpm.nc\"", "toolpath = \"pocket_al7075.nc\"");
  test::CsvTable c;
  const auto slow = run_pocket_case(dir / "slow.toml", dir / "slow", &c);
  CHECK(slow.at("chatter") == 1);
  std::vector<double> t, e;
  for (size_t r = 0; r < c.rows.size(); ++r)
    if (c.number(r, "t") > 0.8 && c.number(r, "t") < 1.5) {  // the entry slot's steady part
      t.push_back(c.number(r, "t"));
      e.push_back(c.number(r, "tcp_y") - c.number(r, "tcp_ref_y"));
    }
  REQUIRE(t.size() > 1000);
  double mean = 0, best = 0, dominant = 0;
  for (double v : e) mean += v / double(e.size());
  for (double f = 20; f <= 400; f += 0.25) {  // Hann-windowed DFT
    std::complex<double> a = 0;
    for (size_t k = 0; k < e.size(); ++k)
      a += (0.5 - 0.5 * std::cos(2 * M_PI * double(k) / double(e.size() - 1))) * (e[k] - mean) *
           std::polar(1.0, -2 * M_PI * f * t[k]);
    if (std::abs(a) > best) best = std::abs(a), dominant = f;
  }
  INFO("6000 rpm: vibration at " << dominant << " Hz");
  CHECK(dominant > 80);  // measured 84.3 Hz
  CHECK(dominant < 87);
  // 18000 rpm, the case as shipped: 0.42 times the lobe, stable, and within the target
  const auto held = run_pocket_case(source + "pocket_al7075_compliant.toml", dir / "held");
  CHECK(held.at("chatter") == 0);
  CHECK(held.at("contour_error_line_steps") > 30000);  // 12000 steps/s: every step of the lines cut
  CHECK(held.at("contour_error_arc_steps") > 20000);
  CHECK(held.at("contour_error_line_rms_m") <= 20e-6);
  CHECK(held.at("contour_error_arc_rms_m") <= 50e-6);
  CHECK(held.at("contour_error_line_rms_m") == Approx(9.8e-6).epsilon(0.1));  // as README quotes
  CHECK(held.at("contour_error_arc_rms_m") == Approx(14.9e-6).epsilon(0.1));
  // the maxima sit at the exact stops' transients and move a few % with the compiler's round-off
  // (gcc 55.2 / 71.5 um, clang 53.9 / 73.5 um; RMS 9.65 / 14.9 and 9.93 / 15.0 um): 15 %
  CHECK(held.at("contour_error_line_max_m") == Approx(55e-6).epsilon(0.15));
  CHECK(held.at("contour_error_arc_max_m") == Approx(72e-6).epsilon(0.15));
  fs::remove_all(dir);
}
