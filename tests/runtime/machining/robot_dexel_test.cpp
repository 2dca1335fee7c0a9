// Robot runs on the dexel stock ([milling] stock = "dexel", docs/stock.md): the robot loop talks to
// the stock through stock::Workpiece as it does to the layered surface.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <vector>

#include "loaded_case.hpp"
#include "machining/robot_machining.hpp"
#include "replay/replay.hpp"
#include "stock/dexel_cut.hpp"
#include "stock/stock_output.hpp"
#include "test_support.hpp"

using namespace robomill;
namespace fs = std::filesystem;

namespace {
struct Run {
  SimulationSummary summary;
  Eigen::Vector3d slot_force = Eigen::Vector3d::Zero();  // mean over the entry slot's steady part, N
  double removed = 0;                                    // m^3, summary.json's
  double swept = 0;  // m^3, the flat end mill's swept volume along the tool tip's own path
  std::map<std::string, double> summary_values;
  double deepest_tip = 0;  // m, the lowest cut_z while over the box
  fs::path dir;
};

// The volume below the top face z = 0 of the box [0, 0.06] x [-0.04, 0] that a flat end mill of
// radius R with its axis along z sweeps along the tips `tips` (workpiece frame, m): on a 0.05 mm
// grid, each cell cut down to the deepest tip whose end face covered it. The reference for the
// removal: the tool's own path (the robot's path error and depth wander) in closed form.
double swept_volume(const std::vector<Eigen::Vector3d>& tips, double R) {
  const double h = 5e-5;
  const int nx = int(0.06 / h), ny = int(0.04 / h);
  std::vector<double> floor(size_t(nx) * ny, 0.0);
  for (const Eigen::Vector3d& c : tips) {
    if (c.z() >= 0) continue;
    const int i0 = std::max(0, int((c.x() - R) / h)), i1 = std::min(nx - 1, int((c.x() + R) / h) + 1);
    const int j0 = std::max(0, int((c.y() + 0.04 - R) / h)), j1 = std::min(ny - 1, int((c.y() + 0.04 + R) / h) + 1);
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j) {
        const double x = (i + 0.5) * h, y = -0.04 + (j + 0.5) * h;
        if ((x - c.x()) * (x - c.x()) + (y - c.y()) * (y - c.y()) <= R * R)
          floor[size_t(i) * ny + j] = std::min(floor[size_t(i) * ny + j], c.z());
      }
  }
  double v = 0;
  for (double f : floor) v -= f * h * h;
  return v;
}

// The tips, the forces and the times of a run's rows (workpiece frame: cut_x, cut_y, cut_z).
struct Rows {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> tip, force;
};
Rows read_rows(const fs::path& dir) {
  const test::CsvTable c = test::read_csv(dir / "timeseries.csv");
  Rows r;
  for (size_t row = 0; row < c.rows.size(); ++row) {
    r.t.push_back(c.number(row, "t"));
    r.tip.emplace_back(c.number(row, "cut_x"), c.number(row, "cut_y"), c.number(row, "cut_z"));
    r.force.emplace_back(c.number(row, "Fx"), c.number(row, "Fy"), c.number(row, "Fz"));
  }
  return r;
}

Run run_pocket(bool dexel) {
  test::LoadedCase lc = test::load_case(test::source("cases/robot6/pocket_al7075.toml"));
  if (dexel) {  // the reader's defaults for stock = "dexel"
    lc.machining.milling->dexel = true;
    lc.machining.milling->resolution = lc.machining.milling->tool.diameter / 100;
    lc.machining.milling->flute_length = 3 * lc.machining.milling->tool.diameter;
  }
  Run r;
  r.dir = test::scratch_dir(dexel ? "robot_pocket_dexel" : "robot_pocket_layered");
  lc.spec.record_frames = dexel;  // for the replay
  machining::RobotMachining job(lc.machining, lc.spec, lc.model);
  if (dexel) replay::write_scene_json(r.dir.string(), *job.scene());
  r.summary = run_simulation(lc.spec, lc.model, r.dir.string(), job.inputs(), &job);
  job.write_outputs(r.dir.string());
  const test::CsvTable c = test::read_csv(r.dir / "timeseries.csv");
  const Eigen::Vector3d origin = lc.machining.milling->pose_origin;  // the workpiece frame is a translation
  long n = 0;
  std::vector<Eigen::Vector3d> tips;
  for (size_t row = 0; row < c.rows.size(); ++row) {
    tips.emplace_back(c.number(row, "cut_x"), c.number(row, "cut_y"), c.number(row, "cut_z"));
    if (tips.back().x() > 0 && tips.back().x() < 0.06 && tips.back().y() < 0 && tips.back().y() > -0.04)
      r.deepest_tip = std::min(r.deepest_tip, tips.back().z());
    const double x = 1e3 * (c.number(row, "tcp_x") - origin.x()), y = 1e3 * (c.number(row, "tcp_y") - origin.y());
    // the entry slot along y = -20 mm, the tool whole in the material and at its feed
    if (!(x > 3 && x < 13 && std::abs(y + 20) < 0.5)) continue;
    r.slot_force += Eigen::Vector3d(c.number(row, "Fx"), c.number(row, "Fy"), c.number(row, "Fz")), ++n;
  }
  REQUIRE(n > 500);
  r.slot_force /= double(n);
  r.swept = swept_volume(tips, 0.5 * lc.machining.milling->tool.diameter);
  for (const auto& [key, value] : job.summary_values()) r.summary_values[key] = value;
  r.removed = r.summary_values.at("removed_volume_m3");
  return r;
}
}  // namespace

TEST_CASE("the robot's G-code pocket on the dexel stock: the layered surface's slot forces within 2 %, the swept volume",
          "[machining][robot6][dexel]") {
  // References: (1) the layered surface (the seed's eraser of matter, checked against Altintas'
  // closed-form slot forces in pocket_job_test.cpp) on the same whole run: the mean forces of the
  // entry slot's steady part within 2 % of the force's magnitude, the criterion; (2) the
  // removed volume against the closed form of the flat end mill swept along the tool tip's own
  // path (the robot's path error and depth wander included, every step's row), within 0.5 %.
  const Run layered = run_pocket(false), dexel = run_pocket(true);
  for (const Run* r : {&layered, &dexel}) {
    INFO("status " << r->summary.status << ": " << r->summary.message);
    REQUIRE(r->summary.status == "complete");
  }
  WARN("slot force, N: dexel (" << dexel.slot_force.transpose() << "), layered (" << layered.slot_force.transpose()
                                << "); removed volume dexel " << dexel.removed * 1e9 << " mm^3, swept "
                                << dexel.swept * 1e9 << " mm^3, layered " << layered.removed * 1e9 << " mm^3");
  CHECK((dexel.slot_force - layered.slot_force).norm() <= 0.02 * layered.slot_force.norm());
  CHECK(dexel.removed == Approx(dexel.swept).epsilon(0.005));
  // the outputs of a dexel run: the machined part (a closed mesh enclosing the removed volume's
  // complement) and its height map; no surface.csv
  CHECK(fs::exists(dexel.dir / "stock.stl"));
  CHECK(fs::exists(dexel.dir / "stock_height.csv"));
  CHECK_FALSE(fs::exists(dexel.dir / "surface.csv"));
  CHECK(dexel.summary_values.at("failed_surface_updates") == 0);
  // the replay draws the stock's height map: every third of the 600 x 400 lines, its deepest
  // point the deepest tip's (the floor the tool left, within the 1 um the end face may wander)
  const std::string page = test::read_text(replay::write_replay(dexel.dir.string()));
  const size_t at = page.find("\"stock_height\":{\"nx\":200,\"ny\":134,");
  REQUIRE(at != std::string::npos);
  const size_t h0 = page.find("\"h\":[", at) + 5, h1 = page.find(']', h0);
  double deepest = 0;
  for (size_t i = h0; i < h1;) {
    const size_t j = std::min(page.find(',', i), h1);
    const std::string v = page.substr(i, j - i);
    if (v != "null") deepest = std::min(deepest, std::stod(v));
    i = j + 1;
  }
  CHECK(deepest == Approx(dexel.deepest_tip).margin(2e-6));
  fs::remove_all(layered.dir);
  fs::remove_all(dexel.dir);
}

namespace {
// Distance in the plane from p to a programmed move (mm): a line from a to b, or an arc about c of
// radius r from angle a0 sweeping `sweep` (rad, > 0 counter-clockwise).
struct Move {
  Eigen::Vector2d a, b, c;
  double r = 0, a0 = 0, sweep = 0;
  bool arc = false;
  double length() const { return arc ? std::abs(sweep) * r : (b - a).norm(); }
  Eigen::Vector2d point(double u) const {  // u from 0 to 1 along the move
    return arc ? Eigen::Vector2d(c + r * Eigen::Vector2d(std::cos(a0 + u * sweep), std::sin(a0 + u * sweep)))
               : Eigen::Vector2d(a + u * (b - a));
  }
  double distance(const Eigen::Vector2d& p) const {
    if (!arc) {
      const Eigen::Vector2d d = b - a;
      const double s = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
      return (p - a - s * d).norm();
    }
    const Eigen::Vector2d q = p - c;
    double phi = std::atan2(q.y(), q.x()) - a0;  // the angle along the sweep's direction from a0
    if (sweep < 0) phi = -phi;
    phi = std::fmod(std::fmod(phi, 2 * M_PI) + 2 * M_PI, 2 * M_PI);
    if (phi <= std::abs(sweep)) return std::abs(q.norm() - r);
    const Eigen::Vector2d e0 = c + r * Eigen::Vector2d(std::cos(a0), std::sin(a0)),
                          e1 = c + r * Eigen::Vector2d(std::cos(a0 + sweep), std::sin(a0 + sweep));
    return std::min((p - e0).norm(), (p - e1).norm());
  }
};
Move line(double x0, double y0, double x1, double y1) {
  Move m;
  m.a = {x0, y0}, m.b = {x1, y1};
  return m;
}
Move arc(double cx, double cy, double r, double a0_deg, double sweep_deg) {
  Move m;
  m.arc = true, m.c = {cx, cy}, m.r = r, m.a0 = a0_deg * M_PI / 180, m.sweep = sweep_deg * M_PI / 180;
  return m;
}
}  // namespace

TEST_CASE("the robot enters the closed pocket by a helix on the dexel stock: volume, the helix's axial force",
          "[machining][robot6][dexel][helix]") {
  // The helix-entry pocket (cases/robot6/pocket_helix_dexel.toml), whole, from the case file.
  // References: (1) the robot's removed volume against the flat end mill swept along the tool
  // tip's own path (as above) within 0.5 %; (2) the closed form of the programmed pocket: the flat
  // turn at the depth leaves a disc of radius 3 + R about the helix's axis (the helix, on the same
  // radius and above that depth, lies inside it) and the outline the tool's sweep along its moves,
  // 1 mm deep: 1 mm times the area of the set within R of the moves in the plane (distances in
  // closed form, the area summed on a 10 um grid), against the same program milled on a rigid
  // machine (the tip driven along the programmed path at its feed, the robot's sweeps and model),
  // within 0.5 %. The robot's own part is not the programmed one (its contour error, 0.24 mm rms on
  // the arcs, widens the cut; the test prints both); (3) the helix's second turn's mean axial force
  // against the same general edge model on that rigid machine (`robomill mill` would do that on a
  // stiff machine, but its [path] stays at one depth, so the test drives it), itself against the
  // end edge's plunge thrust N R (Krc f_a + Kre), f_a the helix's descent a tooth. Tolerance 2 %
  // for the rigid machine: the thrust is 99 % the end edge's edge force (Kre R a tooth, independent
  // of the chip), which only needs the end face on the floor; the robot's tip follows the helix's
  // descent rate once its lag has settled, and the 1 ms rows sample the 300 Hz tooth passing
  // (averaged over 600 rows). 5 % for the plunge's closed form: the helix's flank (the wall and the
  // wedge the previous turn left) adds its own thrust.
  test::LoadedCase lc = test::load_case(test::source("cases/robot6/pocket_helix_dexel.toml"));
  const fs::path dir = test::scratch_dir("robot_pocket_helix_dexel");
  machining::RobotMachining job(lc.machining, lc.spec, lc.model);
  const SimulationSummary summary = run_simulation(lc.spec, lc.model, dir.string(), job.inputs(), &job);
  job.write_outputs(dir.string());
  INFO("status " << summary.status << ": " << summary.message);
  REQUIRE(summary.status == "complete");
  double removed = 0;
  for (const auto& [key, value] : job.summary_values())
    if (key == "removed_volume_m3") removed = value;
  const Rows rows = read_rows(dir);
  const double R = 0.5 * lc.machining.milling->tool.diameter;
  const double swept = swept_volume(rows.tip, R);

  const std::vector<Move> moves = {arc(15, -20, 3, 180, 360),  line(12, -20, 15, -25), arc(20, -25, 5, 180, 90),
                                   line(20, -30, 35, -30),     arc(35, -25, 5, -90, 90), line(40, -25, 40, -15),
                                   arc(40, -10, 5, -90, -180)};
  const double h = 0.01, Rmm = R * 1e3;  // mm
  long inside = 0;
  for (double x = 0.5 * h; x < 60; x += h)
    for (double y = -40 + 0.5 * h; y < 0; y += h) {
      if (x < 15 - 8.5 || x > 45.5) continue;  // (nothing there)
      const Eigen::Vector2d p(x, y);
      if ((p - Eigen::Vector2d(15, -20)).norm() <= 3 + Rmm) {
        ++inside;
        continue;
      }
      for (const Move& m : moves)
        if (m.distance(p) <= Rmm) {
          ++inside;
          break;
        }
    }
  const double closed_form = double(inside) * h * h * 1e-6 * lc.machining.milling->axial_depth;

  // the helix's second turn (the tip from 0.45 to 0.95 mm deep, before it first reaches the depth)
  double Fz = 0;
  long n = 0;
  size_t end = 0;  // the first row at the depth: where the descent ends
  for (size_t i = 0; i < rows.t.size() && !end; ++i) {
    if (rows.tip[i].z() < -0.999e-3) end = i;
    if (rows.tip[i].z() < -0.45e-3 && rows.tip[i].z() > -0.95e-3) Fz += rows.force[i].z(), ++n;
  }
  REQUIRE(n > 500);
  REQUIRE(end > 20);
  Fz /= double(n);
  Eigen::Vector3d before = Eigen::Vector3d::Zero(), after = Eigen::Vector3d::Zero();
  for (size_t i = end - 20; i < end; ++i) before += rows.force[i] / 20;
  for (size_t i = end + 20; i < end + 40; ++i) after += rows.force[i] / 20;

  // the rigid machine: the tip on the programmed path at its feed (15 mm/s along it, the helix's
  // turns down, the flat turn, the outline), the integrator's step, the force of the general model
  // before each step's sweep in the helix's second turn, as the robot's
  const milling::ToolGeometry& tool = lc.machining.milling->tool;
  const stock::EndMill shape = stock::make_end_mill(stock::EndShape::flat, R, 0, 3 * tool.diameter);
  const stock::DexelCutter cutter = stock::make_dexel_cutter(shape, tool);
  stock::DexelStock st({Eigen::Vector2d(0, 0), Eigen::Vector2d(0.06, 0), Eigen::Vector2d(0.06, -0.04), Eigen::Vector2d(0, -0.04)},
                       -0.02, 0, tool.diameter / 100);
  stock::DexelChips chips;
  const double omega = lc.machining.milling->spindle_speed, dt = 2 * M_PI / omega / 40, v = 15e-3;
  struct Piece {
    Move move;
    double z0, z1;  // mm
  };
  const std::vector<Piece> program = {{moves[0], 0.2, -0.4}, {moves[0], -0.4, -1}, {moves[0], -1, -1}, {moves[1], -1, -1},
                                      {moves[2], -1, -1},    {moves[3], -1, -1},   {moves[4], -1, -1}, {moves[5], -1, -1},
                                      {moves[6], -1, -1}};
  double rigid_Fz = 0, helix_turn = 0;
  long m = 0;
  Eigen::Vector3d prev(0.012, -0.020, 0.2e-3);
  double t = 0;
  for (const Piece& pc : program) {
    const double L = std::hypot(pc.move.length(), pc.z1 - pc.z0) * 1e-3;  // m
    if (helix_turn == 0) helix_turn = L / v;
    const int steps = int(std::ceil(L / v / dt));
    for (int k = 1; k <= steps; ++k) {
      const double u = double(k) / steps;
      const Eigen::Vector2d xy = pc.move.point(u) * 1e-3;
      const Eigen::Vector3d tip(xy.x(), xy.y(), 1e-3 * (pc.z0 + u * (pc.z1 - pc.z0)));
      t += L / v / steps;
      if (&pc == &program[1] && tip.z() < -0.45e-3 && tip.z() > -0.95e-3) {
        stock::ToolPose pose;
        pose.tip = tip;
        rigid_Fz += stock::dexel_cutting_force(st, cutter, lc.machining.milling->law, omega * t, pose, chips).z(), ++m;
      }
      stock::remove_swept_by_teeth(st, cutter, omega * (t - L / v / steps), prev, omega * t, tip);
      prev = tip;
    }
  }
  rigid_Fz /= double(m);
  const double rigid_removed = st.removed_volume();
  const milling::CuttingLaw& law = lc.machining.milling->law;
  const double fa = 0.6e-3 / (helix_turn * omega / (2 * M_PI) * tool.teeth);  // m of descent a tooth
  const double plunge = tool.teeth * R * (law.Krc * fa + law.Kre);

  WARN("helix pocket: removed " << removed * 1e9 << " mm^3, swept along the tip " << swept * 1e9
                                << " mm^3, closed form " << closed_form * 1e9 << " mm^3, the rigid machine's "
                                << rigid_removed * 1e9 << " mm^3; second turn's mean Fz: robot "
                                << Fz << " N, rigid machine " << rigid_Fz << " N, plunge closed form " << plunge
                                << " N (f_a " << fa * 1e6 << " um); where the descent ends (t = " << rows.t[end]
                                << " s): 20 ms before (" << before.transpose() << ") N, 20 to 40 ms after ("
                                << after.transpose() << ") N; steps " << summary.steps);
  CHECK(removed == Approx(swept).epsilon(0.005));
  CHECK(rigid_removed == Approx(closed_form).epsilon(0.005));
  CHECK(Fz == Approx(rigid_Fz).epsilon(0.02));
  CHECK(rigid_Fz == Approx(plunge).epsilon(0.05));
  fs::remove_all(dir);
}

TEST_CASE("a tilted flat end mill on the robot: the slot's cross-section is the tilted end face's ellipse arc",
          "[machining][robot6][dexel][tilt]") {
  // cases/robot6/slot_lead_dexel.toml: a 7 deg lead (the workpiece pitched), a straight slot with the
  // tip 1 mm deep. Reference: the closed form of the floor the tilted end face leaves across the
  // feed, z = z_tip - sin(lead) sqrt(R^2 - y^2) (its lowest rim point at each lateral offset y: an
  // ellipse arc of semi-axes R and R sin(lead)), with the robot's own tip (its mean y and depth
  // while the rim crosses the section), on stock_height.csv to one cell (0.1 mm).
  test::LoadedCase lc = test::load_case(test::source("cases/robot6/slot_lead_dexel.toml"));
  const fs::path dir = test::scratch_dir("robot_slot_lead_dexel");
  machining::RobotMachining job(lc.machining, lc.spec, lc.model);
  const SimulationSummary summary = run_simulation(lc.spec, lc.model, dir.string(), job.inputs(), &job);
  job.write_outputs(dir.string());
  INFO("status " << summary.status << ": " << summary.message);
  REQUIRE(summary.status == "complete");
  const double R = 0.5 * lc.machining.milling->tool.diameter, lead = 7 * M_PI / 180, cell = lc.machining.milling->resolution;
  const double xs = 2.05e-3;  // the section: a line of cell centres, 2 mm into the box, the tip passing it by 3 mm
  const Rows rows = read_rows(dir);
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  long n = 0;
  for (const Eigen::Vector3d& c : rows.tip)
    if (c.x() > xs - R && c.x() < xs) tip += c, ++n;  // (the front rim over the section)
  REQUIRE(n > 100);
  tip /= double(n);
  const test::CsvTable hm = test::read_csv(dir / "stock_height.csv");
  long checked = 0;
  double worst = 0;
  for (size_t row = 0; row < hm.rows.size(); ++row) {
    if (std::abs(hm.number(row, "x_m") - xs) > 1e-7) continue;
    const double y = hm.number(row, "y_m") - tip.y();
    const double z = hm.number(row, "height_m");
    if (std::abs(y) < R - 2 * cell) {  // inside the walls' cells
      const double floor = tip.z() - std::sin(lead) * std::sqrt(R * R - y * y);
      worst = std::max(worst, std::abs(z - floor));
      CHECK(z == Approx(floor).margin(cell));
      ++checked;
    } else if (std::abs(y) > R + 2 * cell) {
      CHECK(z == Approx(0).margin(1e-9));  // the top face beside the slot
    }
  }
  WARN("tilted slot: " << checked << " cells across, worst " << worst * 1e6 << " um from the ellipse arc (tip y "
                       << tip.y() * 1e3 << " mm, z " << tip.z() * 1e3 << " mm); steps " << summary.steps);
  CHECK(checked > 80);
  fs::remove_all(dir);
}
