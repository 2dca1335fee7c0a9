#include "milling/modal_tool.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "integrators/generalized_alpha.hpp"

using namespace robomill;
using namespace robomill::milling;

TEST_CASE("the modal tool model has the names and sizes of Eq. 3", "[milling][modal]") {
  ModalDynamics md;
  md.x = {mode_from_mass(922, 0.011, 0.03993), mode_from_modal(2500, 0.03, 5e7)};
  md.y = {mode_from_modal(1100, 0.02, 2e7)};
  Model m = make_modal_tool_model(md);
  CHECK(m.nq == 3);
  CHECK(m.nu == 3);
  CHECK(m.input_index("Fz") == 2);
  CHECK(m.output_index("tcp") == 0);
  CHECK(m.parameter_values[m.parameter_index("x1_mass")] == Approx(0.03993));
  // k = m (2 pi fn)^2 (definition of the natural frequency)
  CHECK(m.parameter_values[m.parameter_index("x1_stiffness")] ==
        Approx(0.03993 * std::pow(2 * M_PI * 922, 2)));
}

TEST_CASE("modal tool: static deflection is F/k per mode, summed per direction", "[milling][modal]") {
  // Reference: statics of Eq. 3, q = f / k; the tool displacement is the sum of its modes.
  ModalDynamics md;
  md.x = {mode_from_modal(900, 0.01, 1e6), mode_from_modal(3000, 0.01, 4e6)};
  md.y = {mode_from_modal(1200, 0.01, 2e6)};
  Model m = make_modal_tool_model(md);
  Data d(m);
  Eigen::VectorXd q(3), qd = Eigen::VectorXd::Zero(3), u(3);
  u << 10, -4, 7;
  q << 10 / 1e6, 10 / 4e6, -4 / 2e6;
  compute_dynamics(m, d, 0, q, qd, u);
  CHECK(d.forces.norm() < 1e-12);
  compute_outputs(m, d, 0, q, qd);
  CHECK(d.output_position(0, 0) == Approx(10 / 1e6 + 10 / 4e6));
  CHECK(d.output_position(1, 0) == Approx(-4 / 2e6));
}

TEST_CASE("modal tool: free vibration follows the damped closed form", "[milling][modal]") {
  // Reference: x(t) = x0 e^{-zeta w t} (cos wd t + zeta / sqrt(1 - zeta^2) sin wd t).
  ModalDynamics md;
  const double fn = 922, zeta = 0.011;
  md.x = {mode_from_mass(fn, zeta, 0.03993)};
  Model m = make_modal_tool_model(md);
  GeneralizedAlphaSettings gs;
  const double w = 2 * M_PI * fn, wd = w * std::sqrt(1 - zeta * zeta);
  gs.step = 2 * M_PI / w / 400;
  GeneralizedAlpha integrator(m, gs);
  Eigen::VectorXd q(1), qd = Eigen::VectorXd::Zero(1), u = Eigen::VectorXd::Zero(3);
  q << 1e-5;
  integrator.initialize(0, q, qd, u, nullptr);
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    integrator.step();
    double t = integrator.time();
    double x = 1e-5 * std::exp(-zeta * w * t) *
               (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t));
    worst = std::max(worst, std::abs(integrator.q()[0] - x));
  }
  CHECK(worst < 1e-3 * 1e-5);  // trapezoidal phase error (w h)^2 / 12 per radian, 5 periods
}

TEST_CASE("modal tool: Jacobians equal finite differences of the dynamics", "[milling][modal]") {
  // Reference: central differences.
  ModalDynamics md;
  md.x = {mode_from_modal(900, 0.01, 1e6)};
  md.y = {mode_from_modal(1200, 0.02, 2e6), mode_from_modal(2500, 0.05, 9e6)};
  Model m = make_modal_tool_model(md);
  Data d(m);
  Eigen::VectorXd q(3), qd(3), u(3), qdd = Eigen::VectorXd::Zero(3);
  q << 1e-5, -2e-5, 3e-6;
  qd << 0.01, 0.02, -0.03;
  u << 5, 6, 7;
  compute_jacobians(m, d, 0, q, qd, qdd, u);
  Eigen::MatrixXd dfdq = d.dforces_dq, dfdqd = d.dforces_dqd, dfdu = d.dforces_du;
  auto f = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b, const Eigen::VectorXd& c) {
    compute_dynamics(m, d, 0, a, b, c);
    return Eigen::VectorXd(d.forces);
  };
  for (int j = 0; j < 3; ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(3);
    e[j] = 1e-7;
    CHECK((dfdq.col(j) - (f(q + e, qd, u) - f(q - e, qd, u)) / 2e-7).norm() < 1e-3 * dfdq.norm());
    CHECK((dfdqd.col(j) - (f(q, qd + e, u) - f(q, qd - e, u)) / 2e-7).norm() <
          1e-6 * dfdqd.norm());
    CHECK((dfdu.col(j) - (f(q, qd, u + e) - f(q, qd, u - e)) / 2e-7).norm() < 1e-6);
  }
}

TEST_CASE("modal tool: a mode along a 3-D direction deflects by d (d . F) / k", "[milling][modal]") {
  // Reference: statics of a mode along unit d: k q = d . F, deflection d q.
  ModalDynamics md;
  const Eigen::Vector3d d = Eigen::Vector3d(0.48, 0.6, 0.64);
  md.directed = {{mode_from_modal(900, 0.01, 2e6), d}};
  md.x = {mode_from_modal(1500, 0.01, 5e6)};
  Model m = make_modal_tool_model(md);
  REQUIRE(m.nq == 2);
  Data data(m);
  Eigen::VectorXd u(3), qd = Eigen::VectorXd::Zero(2), q(2);
  u << 10, -4, 7;
  q << 10 / 5e6, d.dot(u) / 2e6;
  compute_dynamics(m, data, 0, q, qd, u);
  CHECK(data.forces.norm() < 1e-12);
  compute_outputs(m, data, 0, q, qd);
  const Eigen::Vector3d expected = Eigen::Vector3d(10 / 5e6, 0, 0) + d * d.dot(u) / 2e6;
  CHECK((data.output_position.col(0) - expected).norm() < 1e-15);
}

TEST_CASE("modal tool: directed modes along x and y integrate exactly as the x, y lists", "[milling][modal]") {
  // Reference: the x, y lists' model; the same equations term by term, so the same numbers.
  ModalDynamics lists, directed;
  lists.x = {mode_from_modal(900, 0.01, 1e6)};
  lists.y = {mode_from_modal(1200, 0.02, 2e6)};
  directed.directed = {{lists.x[0], Eigen::Vector3d::UnitX()}, {lists.y[0], Eigen::Vector3d::UnitY()}};
  Model a = make_modal_tool_model(lists), b = make_modal_tool_model(directed);
  GeneralizedAlphaSettings gs;
  gs.step = 1e-5;
  GeneralizedAlpha ia(a, gs), ib(b, gs);
  Eigen::VectorXd q(2), qd = Eigen::VectorXd::Zero(2), u(3);
  q << 1e-5, -2e-5;
  u << 3, -2, 5;
  ia.initialize(0, q, qd, u, nullptr), ib.initialize(0, q, qd, u, nullptr);
  for (int i = 0; i < 500; ++i) ia.step(), ib.step();
  CHECK(ia.q() == ib.q());
}
