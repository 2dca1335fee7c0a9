// Ball-end finishing on the robot (cases/robot6/finish_ball_dexel.toml, docs/stock.md "Finishing
// with a ball end on the robot"): the whole G-code raster from the CLI on the 6-axis arm, checked
// from the run's files alone (timeseries.csv, stock_height.csv, summary.json).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "machined_part.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {
// The case's tool and fixture: a 10 mm ball; the block pitched by -10 deg, so that in its frame the
// vertical tool's axis (tip to spindle) is w = (sin 10 deg, 0, cos 10 deg) and the ball's centre is
// tip + R w.
const double R = 0.005, lean = 10 * M_PI / 180;
const Vector3d w(std::sin(lean), 0, std::cos(lean));
const double pass_y[3] = {-0.00205, -0.00255, -0.00305};  // the program's passes, m
const double lx = 0.010, ly = 0.005, cell = 1e-4;         // the block (x 0..lx, y -ly..0) and its cells

struct Row {
  double t;
  Vector3d tip;  // workpiece frame (cut_x, cut_y, cut_z)
  Vector3d F;    // ground axes
};

// The rows of pass k (its y band, moving along x), in time order.
std::vector<Row> pass_rows(const std::vector<Row>& rows, int k) {
  std::vector<Row> out;
  for (const Row& r : rows)
    if (std::abs(r.tip.y() - pass_y[k]) < 2e-4) out.push_back(r);
  return out;
}

// The ball's centre of pass k where it crosses the station x (its rows interpolated linearly),
// from the first crossing inside the block.
Vector3d centre_at(const std::vector<Row>& pass, double x) {
  for (size_t i = 1; i < pass.size(); ++i) {
    const Vector3d a = pass[i - 1].tip + R * w, b = pass[i].tip + R * w;
    if ((a.x() - x) * (b.x() - x) <= 0 && a.x() != b.x()) return a + (b - a) * ((x - a.x()) / (b.x() - a.x()));
  }
  FAIL("pass never crosses x = " << x);
  return Vector3d::Zero();
}

// REFERENCE, the closed form of the scallop between two ball passes: the section of the two
// spheres by the plane x = station, circles of radius R about the centres (y, z) of the passes
// there; the crest is their lower intersection, M - sqrt(R^2 - d^2/4) n (M the midpoint, d the
// centres' distance, n the unit normal to the line of centres pointing up), the scallop the crest
// above the mean of the two floors (each centre less R). With both passes at one depth and s apart:
// h = R - sqrt(R^2 - (s/2)^2).
double closed_form_scallop(const Vector2d& a, const Vector2d& b) {
  const Vector2d m = 0.5 * (a + b), d = b - a;
  Vector2d n(-d.y(), d.x());
  n.normalize();
  if (n.y() < 0) n = -n;
  const Vector2d crest = m - std::sqrt(R * R - d.squaredNorm() / 4) * n;
  return crest.y() - 0.5 * (a.y() + b.y()) + R;
}

// MEASURED on the height map: in the profile z(y) of one station (the cells' centres), each
// groove's arc is a parabola fitted (least squares) to the cells within 0.15 mm of its pass's
// centre (the crests are at least 0.16 mm away: they move from midway by R dz / s towards the
// higher pass, dz < 10 um here) and then to each further cell towards the crest while that cell is
// within 0.2 um of the fit (beyond the crest the profile leaves the arc at the slope difference s /
// R, 0.1: 0.2 um off 2 um past the crest); the circle differs from the parabola by y^4 / 8R^3, 4 nm
// at 0.25 mm. The two arcs' intersection between the passes is the crest, their vertices the floors.
struct Parabola {
  double a = 0, b = 0, c = 0;  // z = a y^2 + b y + c, y in mm from the first pass's centre, z in um
  double at(double y) const { return (a * y + b) * y + c; }
  double vertex() const { return c - b * b / (4 * a); }
};
Parabola fit(const std::vector<double>& y, const std::vector<double>& z) {
  Eigen::MatrixXd A(y.size(), 3);
  Eigen::VectorXd b(y.size());
  for (size_t k = 0; k < y.size(); ++k) {
    A.row(Eigen::Index(k)) << y[k] * y[k], y[k], 1;
    b[Eigen::Index(k)] = z[k];
  }
  const Eigen::Vector3d p = A.colPivHouseholderQr().solve(b);
  return {p[0], p[1], p[2]};
}
double cell_y(int j) { return -ly + (j + 0.5) * cell; }
// The arc of the groove whose pass is at y_centre, grown towards the crest in the direction `step`
// (+1: +y) no further than y_limit (the other pass's centre); y and z as in Parabola, about y_origin.
Parabola groove_arc(const std::vector<double>& profile, double y_centre, int step, double y_limit, double y_origin) {
  std::vector<double> y, z;
  int last = -1;
  for (int j = 0; j < int(profile.size()); ++j)
    if (std::abs(cell_y(j) - y_centre) <= 1.5e-4) {
      y.push_back(1e3 * (cell_y(j) - y_origin)), z.push_back(1e6 * profile[size_t(j)]);
      if (last < 0 || (cell_y(j) - cell_y(last)) * step > 0) last = j;
    }
  REQUIRE(y.size() >= 3);
  Parabola p = fit(y, z);
  for (int j = last + step; j >= 0 && j < int(profile.size()) && (y_limit - cell_y(j)) * step > 0; j += step) {
    const double yj = 1e3 * (cell_y(j) - y_origin), zj = 1e6 * profile[size_t(j)];
    if (std::abs(p.at(yj) - zj) > 0.2) break;
    y.push_back(yj), z.push_back(zj);
    p = fit(y, z);
  }
  return p;
}
double measured_scallop(const std::vector<double>& profile, double y_hi, double y_lo) {
  const Parabola up = groove_arc(profile, y_hi, -1, y_lo, y_hi), down = groove_arc(profile, y_lo, +1, y_hi, y_hi);
  // up - down = 0 between the passes: y in (y_lo - y_hi, 0) mm
  const double qa = up.a - down.a, qb = up.b - down.b, qc = up.c - down.c, span = 1e3 * (y_lo - y_hi);
  double y = -qc / qb;
  if (std::abs(qa) > 1e-9) {
    const double disc = std::sqrt(std::max(0.0, qb * qb - 4 * qa * qc));
    const double r1 = (-qb + disc) / (2 * qa), r2 = (-qb - disc) / (2 * qa);
    y = std::abs(r1 - span / 2) < std::abs(r2 - span / 2) ? r1 : r2;
  }
  REQUIRE(y < 0);
  REQUIRE(y > span);
  return 1e-6 * (up.at(y) - 0.5 * (up.vertex() + down.vertex()));
}

// REFERENCE for the removal: the ball swept along the tool tip's own path (every step's row: the
// arm's path error and depth wander included), the volume below the top face z = 0 of the block on
// a 0.025 mm grid, each cell cut down to the lowest point of any ball over it (the sphere's lower
// surface: the hemisphere's rim stays 4 mm above the 0.2 mm cut).
double swept_ball_volume(const std::vector<Row>& rows) {
  const double h = 2.5e-5;
  const int nx = int(std::lround(lx / h)), ny = int(std::lround(ly / h));
  std::vector<double> floor(size_t(nx) * ny, 0.0);
  for (const Row& r : rows) {
    const Vector3d c = r.tip + R * w;
    if (c.z() - R >= 0) continue;
    const double reach = std::sqrt(R * R - c.z() * c.z());  // the sphere's circle on z = 0
    const int i0 = std::max(0, int((c.x() - reach) / h)), i1 = std::min(nx - 1, int((c.x() + reach) / h) + 1);
    const int j0 = std::max(0, int((c.y() + ly - reach) / h)), j1 = std::min(ny - 1, int((c.y() + ly + reach) / h) + 1);
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j) {
        const double x = (i + 0.5) * h - c.x(), y = -ly + (j + 0.5) * h - c.y(), q = R * R - x * x - y * y;
        if (q > 0) floor[size_t(i) * ny + j] = std::min(floor[size_t(i) * ny + j], c.z() - std::sqrt(q));
      }
  }
  double v = 0;
  for (double f : floor) v -= f * h * h;
  return v;
}

// The second method: `robomill mill` on a rigid machine tool (1e9 N/m at 2 kHz) cutting the same
// first pass: the same tool, law, spindle speed and lead, the arm's own mean depth and feed per
// tooth over the window, into the virgin block along y = -2.05 mm; the mean force over the tip's
// x in [x0, x1] (the block's frame).
Vector3d rigid_machine_mean(const fs::path& dir, double depth, double feed_per_tooth, double x0, double x1) {
  char text[2400];
  std::snprintf(text, sizeof text,
                "[tool]\ndiameter = 0.010\nteeth = 2\nhelix_angle = 0.5235987755982988\nrotation = \"cw\"\n"
                "shape = \"ball\"\nflute_length = 0.02\n"
                "[cutting]\nKtc = 796e6\nKrc = 168.8e6\nKac = 222e6\nKte = 27.7e3\nKre = 30.8e3\nKae = 1.8e3\n"
                "[dynamics]\nx = [{ frequency = 2000.0, damping_ratio = 0.02, stiffness = 1e9 }]\n"
                "y = [{ frequency = 2000.0, damping_ratio = 0.02, stiffness = 1e9 }]\n"
                "[workpiece]\nwidth = 0.010\nheight = 0.005\nstock = \"dexel\"\nresolution = 1e-4\n"
                "[path]\nstart = [-0.0035, -0.00205]\nspindle_speed_rpm = 15000\nfeed_per_tooth = %.9g\n"
                "axial_depth = %.9g\nlead_deg = 10\nsegments = [{ line = [0.012, -0.00205] }]\n"
                "[simulation]\nsteps_per_revolution = 40\nsteps_per_mode_period = 4\n",
                feed_per_tooth, depth);
  std::ofstream(dir / "rigid.toml") << text;
  const auto r = robomill::test::run_command(std::string(ROBOMILL_CLI) + " mill " + (dir / "rigid.toml").string() +
                                             " --plots none --out " + (dir / "rigid").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto ts = robomill::test::read_csv(dir / "rigid" / "timeseries.csv");
  Vector3d mean = Vector3d::Zero();
  int n = 0;
  for (size_t i = 0; i < ts.rows.size(); ++i) {
    const double x = ts.number(i, "tool_x_m");
    if (x < x0 || x > x1) continue;
    mean += Vector3d(ts.number(i, "Fx_N"), ts.number(i, "Fy_N"), ts.number(i, "Fz_N")), ++n;
  }
  REQUIRE(n > 1000);
  return mean / n;
}
}  // namespace

TEST_CASE("the robot's ball-end finishing raster on the dexel stock: scallops, removed volume and force by second methods",
          "[machining][robot6][dexel][finish]") {
  const fs::path dir = robomill::test::scratch_dir("robot_finish");
  const auto run = robomill::test::run_command(std::string(ROBOMILL_CLI) + " simulate " + ROBOMILL_SOURCE_DIR +
                                               "/cases/robot6/finish_ball_dexel.toml --plots none --out " +
                                               (dir / "out").string());
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  const auto summary = nlohmann::json::parse(robomill::test::read_text(dir / "out" / "summary.json"));
  REQUIRE(summary["status"] == "complete");
  CHECK(summary["stock"] == "dexel");
  const auto ts = robomill::test::read_csv(dir / "out" / "timeseries.csv");
  std::vector<Row> rows;
  for (size_t i = 0; i < ts.rows.size(); ++i)
    rows.push_back({ts.number(i, "t"), Vector3d(ts.number(i, "cut_x"), ts.number(i, "cut_y"), ts.number(i, "cut_z")),
                    Vector3d(ts.number(i, "Fx"), ts.number(i, "Fy"), ts.number(i, "Fz"))});
  const std::vector<Row> passes[3] = {pass_rows(rows, 0), pass_rows(rows, 1), pass_rows(rows, 2)};

  // (1) Scallops, at every station x (cell centres) from 1 to 9 mm: measured on stock_height.csv
  // against the closed form at the passes' own centres there (the arm's path error moves them: its
  // stepover differs from the program's 0.5 mm); within 10 % of the closed form's mean over the
  // stations (the criterion), the stations' root-mean-square difference printed.
  const auto hmap = robomill::test::read_csv(dir / "out" / "stock_height.csv");
  const int nx = int(std::lround(lx / cell)), ny = int(std::lround(ly / cell));
  REQUIRE(hmap.rows.size() == size_t(nx) * ny);
  double sum_measured = 0, sum_closed = 0, sum_sq = 0, stepover_sum = 0;
  int stations = 0, misplaced = 0;
  for (int i = 10; i < 90; ++i) {
    const double x = (i + 0.5) * cell;
    std::vector<double> profile(static_cast<size_t>(ny));
    for (int j = 0; j < ny; ++j) {
      const size_t k = size_t(j) * nx + i;  // x fastest
      misplaced += std::abs(hmap.number(k, "x_m") - x) > 1e-9;
      profile[size_t(j)] = hmap.number(k, "height_m");
    }
    Vector2d c[3];
    for (int p = 0; p < 3; ++p) {
      const Vector3d ci = centre_at(passes[p], x);
      c[p] = Vector2d(ci.y(), ci.z());
    }
    for (int p = 0; p < 2; ++p) {
      INFO("station x = " << x * 1e3 << " mm, passes " << p + 1 << " and " << p + 2 << " at y = " << c[p].x() * 1e3
                          << ", " << c[p + 1].x() * 1e3 << " mm, floors " << (c[p].y() - R) * 1e6 << ", "
                          << (c[p + 1].y() - R) * 1e6 << " um");
      const double measured = measured_scallop(profile, c[p].x(), c[p + 1].x());
      const double closed = closed_form_scallop(c[p], c[p + 1]);
      sum_measured += measured, sum_closed += closed, sum_sq += (measured - closed) * (measured - closed);
      stepover_sum += c[p].x() - c[p + 1].x();
      ++stations;
    }
  }
  CHECK(misplaced == 0);
  const double measured = sum_measured / stations, closed = sum_closed / stations;
  const double s = 5e-4, nominal = R - std::sqrt(R * R - s * s / 4);
  std::printf("robot ball finish: scallop %.3f um measured, %.3f um closed form at the passes' own centres (rms "
              "difference %.3f um over %d stations); mean stepover %.4f mm; the program's 0.5 mm: %.3f um\n",
              measured * 1e6, closed * 1e6, std::sqrt(sum_sq / stations) * 1e6, stations, stepover_sum / stations * 1e3,
              nominal * 1e6);
  CHECK(measured == Approx(closed).epsilon(0.1));

  // (2) Removed volume, summary.json's against the ball swept along the tip's own path: within
  // 0.5 % (the criterion; the stock samples the depth at 0.1 mm cells, the reference at
  // 0.025 mm).
  const double removed = summary["removed_volume_m3"].get<double>(), swept = swept_ball_volume(rows);
  std::printf("robot ball finish: removed %.4f mm^3, the ball swept along the tip's path %.4f mm^3 (%.3f %%)\n",
              removed * 1e9, swept * 1e9, 100 * (removed - swept) / swept);
  CHECK(removed == Approx(swept).epsilon(0.005));
  // and the part the user gets: stock.stl closed and oriented (every directed edge met as often by
  // its reverse, its triangles without area left out: tests/machined_part.hpp), enclosing the block (10 x 5 x 2 mm, its bounds) less the removed volume (conservation of
  // material; the STL's float vertices: 1e-6 of the block)
  const robomill::test::StlMesh part = robomill::test::read_binary_stl(dir / "out" / "stock.stl");
  CHECK(part.closed_and_oriented());
  std::printf("robot ball finish: stock.stl has %zu triangles, %zu without area, %zu edges shared by four faces\n",
              part.triangles.size(), part.degenerate_count(), part.edges().non_manifold);
  const Eigen::AlignedBox3d box = part.bounds();
  CHECK((box.min() - Vector3d(0, -ly, -0.002)).norm() < 1e-7);
  CHECK((box.max() - Vector3d(lx, 0, 0)).norm() < 1e-7);
  std::printf("robot ball finish: stock.stl encloses %.4f mm^3, the block less the removed volume %.4f mm^3\n",
              part.volume() * 1e9, (box.volume() - removed) * 1e9);
  CHECK(part.volume() == Approx(box.volume() - removed).margin(1e-6 * box.volume()));

  // (3) Mean force of the first pass's steady part (the tip's x from 1 to 7 mm: the ball's whole
  // front in the block; the arm's speed settled over the 18 mm before it), in the block's frame
  // (the ground force turned by the fixture's pitch), against `robomill mill` on a rigid machine
  // cutting the same pass at the arm's own mean depth and feed per tooth there. Tolerance 2 % of the
  // force: the arm's depth wanders by 10 um along the window (5 % of the depth; its slope adds a
  // descent's chip on the ball's bottom, and the force is not linear in the depth) and its feed
  // direction by its lateral drift; the rigid machine cuts at one depth.
  const double x0 = 0.001, x1 = 0.007;
  Vector3d robot = Vector3d::Zero();
  double depth = 0, t0 = 0, t1 = 0, xa = 0, xb = 0;
  int n = 0;
  for (const Row& r : passes[0]) {
    if (r.tip.x() < x0 || r.tip.x() > x1) continue;
    // ground to the block's frame: R^T F with R = Ry(-10 deg)
    const Vector3d F(std::cos(lean) * r.F.x() + std::sin(lean) * r.F.z(), r.F.y(),
                     -std::sin(lean) * r.F.x() + std::cos(lean) * r.F.z());
    robot += F, depth += R * (1 - std::cos(lean)) - r.tip.z();  // the ball's lowest point below the top
    if (n == 0) t0 = r.t, xa = r.tip.x();
    t1 = r.t, xb = r.tip.x(), ++n;
  }
  REQUIRE(n > 1000);
  robot /= n, depth /= n;
  const double fz = (xb - xa) / (t1 - t0) / (2 * 15000.0 / 60);
  const Vector3d rigid = rigid_machine_mean(dir, depth, fz, x0, x1);
  std::printf("robot ball finish, pass 1 (depth %.2f um, %.4f mm a tooth): robot (%.2f, %.2f, %.2f) N, rigid machine "
              "(%.2f, %.2f, %.2f) N, %.2f %% of the force apart\n",
              depth * 1e6, fz * 1e3, robot.x(), robot.y(), robot.z(), rigid.x(), rigid.y(), rigid.z(),
              100 * (robot - rigid).norm() / rigid.norm());
  CHECK((robot - rigid).norm() <= 0.02 * rigid.norm());
}
