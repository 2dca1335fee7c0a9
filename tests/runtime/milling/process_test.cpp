#include "milling/process.hpp"

#include <catch2/catch.hpp>
#include <cmath>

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
