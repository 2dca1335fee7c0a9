#include "milling/process.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <filesystem>
#include <memory>
#include <unistd.h>

#include "core/registry.hpp"
#include "test_support.hpp"

#include "integrators/generalized_alpha.hpp"
#include "milling/modal_tool.hpp"

using namespace robomill;
using namespace robomill::milling;
using Eigen::Vector2d;

namespace {
struct Setup {
  Model model;
  Tool tool;
  CuttingLaw law;
  std::unique_ptr<Surface> surface;
  double speed = 8000 * 2 * M_PI / 60;
  double feed = 5e-5;
  ToolPath path;
  Setup(double stiffness, double feed_per_tooth = 5e-5) : feed(feed_per_tooth) {
    ModalDynamics md;
    md.x = {mode_from_modal(2000, 0.05, stiffness)};
    md.y = {mode_from_modal(2000, 0.05, stiffness)};
    model = make_modal_tool_model(md);
    ToolGeometry g;
    g.diameter = 0.01, g.teeth = 2, g.rotation = Rotation::clockwise;
    tool = make_tool(g, 1e-3, 1e-3);
    law.Ktc = 6e8, law.Krc = 2e8, law.Kte = 1e4, law.Kre = 5e3;
    surface = std::make_unique<Surface>(Surface::rectangle(0.06, 0.02), 1, 0.00125);
    // the slot up to x = 0.02 already cut (half immersion, tool centre on y = 0)
    std::vector<Vector2d> pts, hull;
    for (int i = 0; i < 720; ++i) {
      double a = 2 * M_PI * i / 720;
      pts.push_back(Vector2d(-0.005, 0) + 0.005 * Vector2d(std::cos(a), std::sin(a)));
      pts.push_back(Vector2d(0.02, 0) + 0.005 * Vector2d(std::cos(a), std::sin(a)));
    }
    convex_hull(pts, hull);
    EraseWorkspace ws;
    surface->erase(0, hull, ws);
    double v = feed * 2 * speed / (2 * M_PI);
    path = ToolPath(Vector2d(0.02, 0), v);
    path.line_to(Vector2d(0.05, 0));
  }
};
}  // namespace

TEST_CASE("the process never touches the surface in evaluate, only in accept", "[milling][process]") {
  // Reference: the InputProvider contract (trial evaluations have no side effects).
  Setup s(1e7);
  MillingProcess p(s.model, 0, {0, 1, 2}, s.tool, s.law, *s.surface, s.speed, s.path);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2), qd = q, u = Eigen::VectorXd::Zero(3);
  p.start(0, q, qd);
  const double area = s.surface->area(0);
  for (int i = 0; i < 20; ++i) p.evaluate(1e-4 + 1e-6 * i, q, qd, u);
  CHECK(s.surface->area(0) == area);
  p.accept(1e-4, q, qd);
  CHECK(s.surface->area(0) < area);
}

TEST_CASE("process input Jacobian equals finite differences of evaluate", "[milling][process]") {
  // Reference: central differences of the force inputs with respect to the coordinates.
  Setup s(1e7);
  MillingProcess p(s.model, 0, {0, 1, 2}, s.tool, s.law, *s.surface, s.speed, s.path);
  Eigen::VectorXd q(2), qd = Eigen::VectorXd::Zero(2), u = Eigen::VectorXd::Zero(3);
  q << 2e-6, -1e-6;
  p.start(0, q, qd);
  const double t = 0.94e-3;  // tooth 0 at 45 deg below +x, inside the cut
  Eigen::MatrixXd J, Jd;
  CHECK_FALSE(p.input_jacobians(t, q, qd, J, Jd));  // off by default (see ProcessSettings)
  REQUIRE(p.force_jacobian(t, q, qd, J, Jd));
  for (int j = 0; j < 2; ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(2), up = u, um = u;
    e[j] = 1e-9;
    p.evaluate(t, q + e, qd, up);
    p.evaluate(t, q - e, qd, um);
    Eigen::VectorXd fd = (up - um) / 2e-9;
    CHECK((J.col(j) - fd).norm() <= 1e-4 * J.norm());
  }
  CHECK(J.norm() > 0);
}

TEST_CASE("a stiff modal tool driven by the process cuts Altintas' mean force", "[milling][process]") {
  // Reference: Altintas' closed-form mean force for half-immersion down-milling (see
  // forces_test.cpp), with the generalized-alpha integrator and the coupling in the loop; the
  // tool is stiff (1e11 N/m) so its deflection (< 1 nm) leaves the chip alone; the feed is small
  // against the radius (f/R = 0.2 %) since the closed form assumes h = f sin(phi).
  Setup s(1e11, 1e-5);
  ProcessSettings ps;
  ps.spindle_angle0 = 0.5 * 2 * M_PI / 720;  // samples half-way between entry and exit angles
  // chords of the tip path sag by R d^2 / 8: 10 nm here, 0.1 % of the 10 um chip
  ps.surface_angle_step = 0.25 * M_PI / 180;
  MillingProcess p(s.model, 0, {0, 1, 2}, s.tool, s.law, *s.surface, s.speed, s.path, ps);
  GeneralizedAlphaSettings gs;
  const double rev = 2 * M_PI / s.speed;
  gs.step = rev / 720;
  gs.rho_infinity = 0.8;
  GeneralizedAlpha integrator(s.model, gs);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2), qd = q, u = Eigen::VectorXd::Zero(3);
  p.start(0, q, qd);
  integrator.initialize(0, q, qd, u, &p);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i = 1; i <= 720 * 4; ++i) {
    integrator.step();
    if (i > 720 * 3) mean += p.accepted_force() / 720;
  }
  const double N = 2, a = 1e-3, c = s.feed, st = M_PI / 2, ex = M_PI;
  auto Fx = [&](double f) {
    return N * a * c / (8 * M_PI) * (6e8 * std::cos(2 * f) - 2e8 * (2 * f - std::sin(2 * f))) +
           N * a / (2 * M_PI) * (-1e4 * std::sin(f) + 5e3 * std::cos(f));
  };
  auto Fy = [&](double f) {
    return N * a * c / (8 * M_PI) * (6e8 * (2 * f - std::sin(2 * f)) + 2e8 * std::cos(2 * f)) -
           N * a / (2 * M_PI) * (1e4 * std::cos(f) + 5e3 * std::sin(f));
  };
  CHECK(mean.x() == Approx(Fx(ex) - Fx(st)).epsilon(0.005));
  CHECK(mean.y() == Approx(Fy(ex) - Fy(st)).epsilon(0.005));
}

namespace {
// A tool frame placed anywhere (cases/validation/tool_on_gimbal.toml: disp(x, y, z) rotz(c) roty(b)
// rotx(a)), the Appendix D-like cut on a box, half immersion.
struct SpatialSetup {
  Model model;
  Tool tool;
  CuttingLaw law;
  double speed = 8000 * 2 * M_PI / 60;
  SpatialSetup() {
    static const std::string cache = robomill::test::scratch_dir("process_cache").string();
    ::setenv("ROBOMILL_CACHE", cache.c_str(), 1);
    model = load_model(std::string(ROBOMILL_SOURCE_DIR) + "/cases/validation/tool_on_gimbal.toml");
    ToolGeometry g;
    g.diameter = 0.01, g.teeth = 2, g.rotation = Rotation::counter_clockwise;
    tool = make_tool(g, 2e-3, 1e-3);  // two layers down to 2 mm
    law.Ktc = 5.5e8, law.Krc = 2e8, law.Kac = 1e8, law.Kte = 1e4, law.Kre = 5e3, law.Kae = 2e3;
  }
  // The ground force on the tool with its tip at `tip` (ground) and its frame rotated by R.
  Eigen::Vector3d force(const Eigen::Matrix3d& Rw, const Eigen::Vector3d& origin, const Eigen::Vector3d& tip,
                        const Eigen::Matrix3d& R, const Eigen::Vector3d& axis, double t,
                        MillingProcess** keep = nullptr) {
    static std::unique_ptr<Surface> surface;
    static std::unique_ptr<MillingProcess> p;
    surface = std::make_unique<Surface>(Surface::rectangle(0.04, 0.02), tool.discs, 0.00125);
    p = std::make_unique<MillingProcess>(model, 0, std::array<int, 3>{0, 1, 2}, tool, law, *surface, speed, ToolPath());
    SpatialPlacement pl;
    pl.rotation = Rw, pl.origin = origin, pl.tool_axis = axis, pl.depth_limit = 2e-3;
    pl.max_tilt = M_PI / 180, pl.plunge_tolerance = 1e-4;
    p->place(pl);
    const Eigen::Vector3d zyx = R.eulerAngles(2, 1, 0);
    Eigen::VectorXd q(6), qd = Eigen::VectorXd::Zero(6), u = Eigen::VectorXd::Zero(3);
    q << tip, zyx;
    p->start(t, q, qd);
    p->evaluate(t, q, qd, u);
    if (keep) *keep = p.get();
    return u;
  }
};
Eigen::Matrix3d rot(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}
}  // namespace

TEST_CASE("in space the milling force turns with the tool frame and the workpiece", "[milling][process][spatial]") {
  // Reference: frame invariance. The same cut (tool centre just off the box's corner, tip 1 mm deep) gives
  // the same force whichever tool-frame axis is the tool's (z pointing down, or x pointing down with
  // tool_axis = "x"), and rotating the whole scene by Q (tool axis now along ground x) rotates the
  // force by Q: same magnitude, the axial force along the tool axis.
  SpatialSetup s;
  const Eigen::Vector3d o(0.5, 0.2, 0.3), tip_w(-2e-3, 1e-3, -1e-3);  // outside the box, its rim in the corner
  const Eigen::Matrix3d Rz_down = rot(Eigen::Vector3d::UnitX(), M_PI);        // z -> -z
  const Eigen::Matrix3d Rx_down = rot(Eigen::Vector3d::UnitY(), M_PI / 2);    // x -> -z
  const Eigen::Matrix3d Q = rot(Eigen::Vector3d(0.3, -1.0, 0.4), 1.1);
  int cutting = 0;
  for (double t = 1e-4; t < 7.5e-3; t += 2.3e-4) {
    const Eigen::Vector3d Fa = s.force(Eigen::Matrix3d::Identity(), o, o + tip_w, Rz_down, Eigen::Vector3d::UnitZ(), t);
    const Eigen::Vector3d Fb = s.force(Eigen::Matrix3d::Identity(), o, o + tip_w, Rx_down, Eigen::Vector3d::UnitX(), t);
    const Eigen::Vector3d oc(-0.2, 1.0, 0.7);
    const Eigen::Vector3d Fc = s.force(Q, oc, oc + Q * tip_w, Q * Rz_down, Eigen::Vector3d::UnitZ(), t);
    CHECK((Fb - Fa).norm() <= 1e-12 * (1 + Fa.norm()));
    CHECK(Fc.norm() == Approx(Fa.norm()).epsilon(1e-12).margin(1e-12));
    CHECK((Fc - Q * Fa).norm() <= 1e-10 * (1 + Fa.norm()));
    CHECK(Fc.dot(Q.col(2)) == Approx(Fa.z()).margin(1e-9));  // the axial force, along the normal
    if (Fa.norm() > 1) ++cutting;
  }
  CHECK(cutting >= 3);
}

TEST_CASE("in space the axial depth follows the tool height", "[milling][process][spatial]") {
  // Reference: Eq. 4 with a straight-fluted tool is linear in the axial depth (every force term,
  // shear and edge, is per unit of engaged length), so the force of a tip d below the top face is
  // d / 1 mm times that at 1 mm; a tip above the top face does not cut.
  SpatialSetup s;
  const Eigen::Vector3d o(0, 0, 0.5);
  const Eigen::Matrix3d down = rot(Eigen::Vector3d::UnitX(), M_PI);
  for (double t : {1.3e-3, 2.9e-3, 4.1e-3}) {
    const Eigen::Vector3d F1 = s.force(Eigen::Matrix3d::Identity(), o, o + Eigen::Vector3d(0.01, 0, -1e-3), down,
                                       Eigen::Vector3d::UnitZ(), t);
    REQUIRE(F1.norm() > 1);
    for (double d : {0.25e-3, 0.6e-3, 1.5e-3, 1.9e-3}) {
      const Eigen::Vector3d F = s.force(Eigen::Matrix3d::Identity(), o, o + Eigen::Vector3d(0.01, 0, -d), down,
                                        Eigen::Vector3d::UnitZ(), t);
      CHECK((F - d / 1e-3 * F1).norm() <= 1e-12 * F1.norm());
    }
    const Eigen::Vector3d above = s.force(Eigen::Matrix3d::Identity(), o, o + Eigen::Vector3d(0.01, 0, 1e-4), down,
                                          Eigen::Vector3d::UnitZ(), t);
    CHECK(above.norm() == 0);
  }
}

TEST_CASE("in space a tilted or plunging tool stops the run", "[milling][process][spatial]") {
  // Reference: the 2.5-D model's limits (SpatialPlacement): a tool axis 5 deg from the workpiece
  // normal (limit 1 deg), a tool end going down into uncut material.
  SpatialSetup s;
  const Eigen::Vector3d o(0, 0, 0.5);
  MillingProcess* p = nullptr;
  const Eigen::Matrix3d tilted = rot(Eigen::Vector3d::UnitY(), 5 * M_PI / 180) * rot(Eigen::Vector3d::UnitX(), M_PI);
  s.force(Eigen::Matrix3d::Identity(), o, o + Eigen::Vector3d(0.01, 0, -1e-3), tilted, Eigen::Vector3d::UnitZ(), 1e-3, &p);
  Eigen::VectorXd q(6), qd = Eigen::VectorXd::Zero(6);
  q << o + Eigen::Vector3d(0.01, 0, -1e-3), tilted.eulerAngles(2, 1, 0);
  try {
    p->accept(1.1e-3, q, qd);
    FAIL("no stop");
  } catch (const IntegrationFailure& e) {
    CHECK(std::string(e.what()).find("the tool cuts with its axis 5 deg from the workpiece normal (limit 1 deg)") != std::string::npos);
    CHECK(std::string(e.what()).find("3-D stock") != std::string::npos);
  }
  const Eigen::Matrix3d down = rot(Eigen::Vector3d::UnitX(), M_PI);
  s.force(Eigen::Matrix3d::Identity(), o, o + Eigen::Vector3d(0.02, -0.01, -0.5e-3), down, Eigen::Vector3d::UnitZ(), 1e-3, &p);
  q << o + Eigen::Vector3d(0.02, -0.01, -0.7e-3), down.eulerAngles(2, 1, 0);
  try {
    p->accept(1.1e-3, q, qd);
    FAIL("no stop");
  } catch (const IntegrationFailure& e) {
    CHECK(std::string(e.what()).find("the tool plunges: its end is 0.7 mm deep in uncut material") != std::string::npos);
  }
}

namespace {
// A slot along y = -10 mm through the SpatialSetup box (layers of 1 mm down to 2 mm, so a boundary
// at 1 mm), from x = -6 mm (clear of the box) at 50 um per tooth, the tip at depth(t); accepted
// step by step as an integrator would. Returns the failure's text, empty if the slot was cut.
std::string cut_slot(SpatialSetup& s, double depth_tolerance, const std::function<double(double)>& depth,
                     double length = 0.02) {
  Surface surface(Surface::rectangle(0.04, 0.02), s.tool.discs, 0.00125);
  MillingProcess p(s.model, 0, {0, 1, 2}, s.tool, s.law, surface, s.speed, ToolPath());
  SpatialPlacement pl;
  pl.depth_limit = 2e-3, pl.max_tilt = M_PI / 180, pl.plunge_tolerance = 1e-4, pl.depth_tolerance = depth_tolerance;
  p.place(pl);
  const double h = 2 * M_PI / s.speed / 30, v = 5e-5 * s.tool.teeth * s.speed / (2 * M_PI);
  const Eigen::Matrix3d down = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Eigen::VectorXd q(6), qd = Eigen::VectorXd::Zero(6);
  auto at = [&](double t) { q << -0.006 + v * t, -0.01, -depth(t), down.eulerAngles(2, 1, 0); };
  at(0);
  p.start(0, q, qd);
  try {
    for (double t = h; v * t < length; t += h) at(t), p.accept(t, q, qd);
  } catch (const IntegrationFailure& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("in space tip wander about a layer boundary within depth_tolerance is not a plunge; a real one is",
          "[milling][process][spatial]") {
  // Reference: the depth logic's definition (SpatialPlacement). The tip wanders +-25 um at 2 Hz
  // about the 1 mm boundary between the two layers, the robot case of issue 20: with no tolerance
  // it is a plunge the first time the tip comes down again into the lower layer it left uncut
  // under its end face (3.3 mm of slot while it was above); with depth_tolerance = 0.1 mm the slot
  // is cut to its end. A tip going down to 1.3 mm (2 um a step, far below plunge_tolerance) plunges
  // once it is the tolerance into the uncut lower layer.
  SpatialSetup s;
  auto wander = [](double t) { return 1e-3 + 25e-6 * std::sin(2 * M_PI * 2 * t); };
  const std::string strict = cut_slot(s, 0, wander);
  INFO(strict);
  CHECK(strict.find("the tool plunges: its end is 1") != std::string::npos);
  CHECK(cut_slot(s, 1e-4, wander).empty());
  const double h = 2 * M_PI / s.speed / 30;
  auto plunge = [h](double t) { return t < 0.9 ? 1e-3 : std::min(1.3e-3, 1e-3 + 2e-6 * (t - 0.9) / h); };
  const std::string real = cut_slot(s, 1e-4, plunge);
  INFO(real);
  CHECK(real.find("the tool plunges: its end is 1.1") != std::string::npos);
  CHECK(real.find("um into the layer from 1 mm down (depth_tolerance = 100 um") != std::string::npos);
  CHECK(real.find("y = -10 mm") != std::string::npos);
}

TEST_CASE("the tilt the 2.5-D surface represents is where the end face's rim or the flank leaves the tolerance",
          "[milling][process][spatial]") {
  // Reference: the bound's geometry, min(asin(tol / R), atan(tol / depth)): a 10 mm tool 1 mm deep
  // with a 0.2 mm tolerance, asin(0.04) = 2.2924 deg (the rim); 6 mm deep, atan(0.2 / 6) = 1.9091
  // deg (the flank); the seed's 0.05 mm cut with a 10 um tolerance, asin(0.002) = 0.11459 deg.
  CHECK(max_representable_tilt(5e-3, 1e-3, 2e-4) * 180 / M_PI == Approx(2.29244).epsilon(1e-5));
  CHECK(max_representable_tilt(5e-3, 6e-3, 2e-4) * 180 / M_PI == Approx(1.90915).epsilon(1e-5));
  CHECK(max_representable_tilt(5e-3, 5e-5, 1e-5) * 180 / M_PI == Approx(0.114592).epsilon(1e-5));
  // a tilted tool that does not cut (clear of the box) goes on: the tilt matters where it cuts
  SpatialSetup s;
  const Eigen::Vector3d o(0, 0, 0.5);
  MillingProcess* p = nullptr;
  const Eigen::Matrix3d tilted = rot(Eigen::Vector3d::UnitY(), 5 * M_PI / 180) * rot(Eigen::Vector3d::UnitX(), M_PI);
  const Eigen::Vector3d clear = o + Eigen::Vector3d(-0.01, 0.01, 1e-3);
  s.force(Eigen::Matrix3d::Identity(), o, clear, tilted, Eigen::Vector3d::UnitZ(), 1e-3, &p);
  Eigen::VectorXd q(6), qd = Eigen::VectorXd::Zero(6);
  q << clear, tilted.eulerAngles(2, 1, 0);
  CHECK_NOTHROW(p->accept(1.1e-3, q, qd));
}

namespace {
// A sample event every `every` integrator steps (a discrete controller's clock) that owns no input;
// optionally a stiff spring on x and y offered without a Jacobian (u += -K q), which makes the
// full step's Newton iteration diverge.
struct SampleClock : InputProvider {
  double period = 0, K = 0;
  void evaluate(double, const Eigen::VectorXd& q, const Eigen::VectorXd&, Eigen::VectorXd& u) override {
    u[0] -= K * q[0], u[1] -= K * q[1];
  }
  double next_event_time(double t) const override {
    return period > 0 ? period * (std::floor(t / period + 1e-9) + 1) : 1e300;
  }
};
struct RowForces {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), mean_samples = Eigen::Vector3d::Zero(),
                  mean_others = Eigen::Vector3d::Zero();
  double area = 0;
  long recovered = 0;
};
// The stiff modal tool's half-immersion cut for 4 revolutions; the rows are the integrator's inputs
// after each step (what timeseries.csv writes), averaged over the last revolution.
RowForces cut_rows(int steps_per_revolution, int sample_every, double hidden_K = 0) {
  Setup s(1e11, 1e-5);
  ProcessSettings ps;
  ps.spindle_angle0 = 0.5 * 2 * M_PI / 720;
  ps.surface_angle_step = 0.25 * M_PI / 180;
  MillingProcess p(s.model, 0, {0, 1, 2}, s.tool, s.law, *s.surface, s.speed, s.path, ps);
  const double rev = 2 * M_PI / s.speed, h = rev / steps_per_revolution;
  SampleClock clock;
  clock.period = sample_every * h;
  clock.K = hidden_K;
  InputStack stack;
  stack.add(&p);
  stack.add(&clock);
  GeneralizedAlphaSettings gs;
  gs.step = h;
  gs.rho_infinity = 0.8;
  GeneralizedAlpha integrator(s.model, gs);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2), qd = q, u = Eigen::VectorXd::Zero(3);
  p.start(0, q, qd);
  integrator.initialize(0, q, qd, u, &stack);
  RowForces r;
  int samples = 0, others = 0;
  for (int i = 1; i <= steps_per_revolution * 4; ++i) {
    integrator.step(i * h);
    if (i <= steps_per_revolution * 3) continue;
    const Eigen::Vector3d F = integrator.inputs().head<3>() + Eigen::Vector3d(hidden_K * integrator.q()[0],
                                                                               hidden_K * integrator.q()[1], 0);
    r.mean += F / steps_per_revolution;
    if (i % sample_every == 0)
      r.mean_samples += F, ++samples;
    else
      r.mean_others += F, ++others;
  }
  r.mean_samples /= std::max(samples, 1);
  r.mean_others /= std::max(others, 1);
  r.area = s.surface->area(0);
  r.recovered = integrator.recovered_steps();
  return r;
}
// Altintas' closed-form mean force of the Setup's half-immersion down-milling (the test above).
Eigen::Vector2d setup_mean_force(double c) {
  const double N = 2, a = 1e-3, st = M_PI / 2, ex = M_PI;
  auto Fx = [&](double f) {
    return N * a * c / (8 * M_PI) * (6e8 * std::cos(2 * f) - 2e8 * (2 * f - std::sin(2 * f))) +
           N * a / (2 * M_PI) * (-1e4 * std::sin(f) + 5e3 * std::cos(f));
  };
  auto Fy = [&](double f) {
    return N * a * c / (8 * M_PI) * (6e8 * (2 * f - std::sin(2 * f)) + 2e8 * std::cos(2 * f)) -
           N * a / (2 * M_PI) * (1e4 * std::cos(f) + 5e3 * std::sin(f));
  };
  return {Fx(ex) - Fx(st), Fy(ex) - Fy(st)};
}
}  // namespace

TEST_CASE("each row's milling force is the force of the step integrated, on controller samples too",
          "[milling][process]") {
  // Reference: Altintas' closed-form mean force (as above). A controller sample at the end of a
  // step restarts the accelerations after the surface lost what that step swept; the force at the
  // accepted state must still be the step's (it was a third of it on a robot's pocket), on the rows
  // and in the restart. Samples every step: every row is a sample row; every 3 steps: the sample
  // rows' mean equals the other rows'.
  const Eigen::Vector2d want = setup_mean_force(1e-5);
  for (int every : {1, 3}) {
    SECTION("a sample every " + std::to_string(every) + " steps") {
      const RowForces r = cut_rows(720, every);
      INFO("rows " << r.mean.transpose() << ", samples " << r.mean_samples.transpose() << ", others "
                   << r.mean_others.transpose() << ", closed form " << want.transpose());
      CHECK(r.mean.x() == Approx(want.x()).epsilon(0.005));
      CHECK(r.mean.y() == Approx(want.y()).epsilon(0.005));
      if (every > 1) {  // every third row against the other two (the waveform's sampling: 1 %)
        CHECK((r.mean_samples - r.mean_others).head<2>().norm() <= 0.02 * want.norm());
      }
    }
  }
}

TEST_CASE("sub-steps after a Newton failure cut as the same run at the sub-step does", "[milling][process]") {
  // Reference: the same cut at half the step (which needs no recovery): the process erases the
  // surface at every accepted sub-step and the controller's samples (every 2 full steps) still end
  // steps, so the removed area and the rows' forces are those of the half-step run. The hidden
  // spring (8.7e12 N/m against the 633 kg modal mass) makes each full step's fixed point diverge.
  const double rev = 2 * M_PI / (8000 * 2 * M_PI / 60), h = rev / 360;
  // generalized-alpha at rho_inf = 0.8: d(q_new)/d(qdd_new) = beta h^2 (1 - alpha_f) / (1 - alpha_m)
  const double am = 0.6 / 1.8, af = 0.8 / 1.8, beta = 0.25 * std::pow(1 - am + af, 2);
  const double m = 1e11 / std::pow(2 * M_PI * 2000, 2), dq = beta * h * h * (1 - af) / (1 - am);
  const double K = 1.5 * (m + dq * 1e11) / dq;  // errors grow by 1.5 per iteration at h, by 0.38 at h / 2
  const RowForces recovered = cut_rows(360, 2, K);
  // the reference: half the step, samples at the same times
  RowForces reference = cut_rows(720, 4, K);
  CHECK(recovered.recovered > 0);
  CHECK(reference.recovered == 0);
  INFO("recovered " << recovered.mean.transpose() << " reference " << reference.mean.transpose());
  CHECK(recovered.area == Approx(reference.area).epsilon(1e-9));
  // the recovered run's rows are every other row of the reference: the same mean within the ripple
  CHECK((recovered.mean - reference.mean).head<2>().norm() <= 0.01 * reference.mean.head<2>().norm());
}

namespace {
// A massless compliance C in series at the tool point (m/N, ground axes): the tip deflects by C F.
struct SeriesSpring : TipCompliance {
  Eigen::Matrix3d C;
  void deflection_map(double, Eigen::Vector3d& a, Eigen::Matrix3d& G) override { a.setZero(), G = C; }
  Eigen::Vector3d deflection() const override { return Eigen::Vector3d::Zero(); }
  void start(double, const Eigen::Vector3d&) override {}
  void accept(double, const Eigen::Vector3d&) override {}
};
}  // namespace

TEST_CASE("with a compliance in series the force is the tip's, and its Jacobian follows", "[milling][process]") {
  // References: the force at the tip the compliance puts it at (F = force at frame + C F, the
  // process without the compliance evaluated there), and central differences of evaluate for
  // (I - D C)^-1 D J, the tip moving with the frame and by C dF.
  Setup s(1e7);
  SeriesSpring spring;
  spring.C << 4e-8, 1e-8, 0, 1e-8, 3e-8, 0, 0, 0, 1e-8;
  MillingProcess p(s.model, 0, {0, 1, 2}, s.tool, s.law, *s.surface, s.speed, s.path);
  MillingProcess plain(s.model, 0, {0, 1, 2}, s.tool, s.law, *s.surface, s.speed, s.path);
  p.set_tip_compliance(&spring);
  Eigen::VectorXd q(2), qd = Eigen::VectorXd::Zero(2), u = Eigen::VectorXd::Zero(3), v = u;
  q << 2e-6, -1e-6;
  p.start(0, q, qd);
  plain.start(0, q, qd);
  const double t = 0.94e-3;  // inside the cut
  p.evaluate(t, q, qd, u);
  // the tip C F further: the plain process with the modal coordinates moved by C F (x, y modes)
  const Eigen::Vector3d F = u.head<3>(), shift = spring.C * F;
  plain.evaluate(t, q + shift.head<2>(), qd, v);
  CHECK(F.norm() > 10);
  CHECK((v - u).norm() <= 1e-9 * F.norm());
  Eigen::MatrixXd J, Jd;
  REQUIRE(p.force_jacobian(t, q, qd, J, Jd));
  for (int j = 0; j < 2; ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(2), up = u, um = u;
    e[j] = 1e-9;
    p.evaluate(t, q + e, qd, up);
    p.evaluate(t, q - e, qd, um);
    const Eigen::VectorXd fd = (up - um) / 2e-9;
    CHECK((J.col(j) - fd).norm() <= 1e-4 * J.norm());
  }
}
