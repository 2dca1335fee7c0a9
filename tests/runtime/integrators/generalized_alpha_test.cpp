// The fixed-step generalized-alpha integrator against conservation laws and a second method.
#include <catch2/catch.hpp>

#include "core/registry.hpp"
#include "integrators/cvode.hpp"
#include "integrators/generalized_alpha.hpp"

using namespace robomill;

namespace {
double total_energy(const Model& model, Data& data, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  compute_energy(model, data, 0, q, qd);
  return data.kinetic_energy + data.potential_energy;
}
}  // namespace

// Reference: conservation of energy of an undamped, unforced system. The trapezoidal rule
// (rho_inf = 1) keeps the energy error bounded, of order (omega h)^2, with no drift.
TEST_CASE("trapezoidal rule conserves the double pendulum's energy over 10 s", "[integrators]") {
  const Model model = load_model("double_pendulum");
  Data data(model);
  GeneralizedAlphaSettings s;
  s.step = 2e-5;
  s.rho_infinity = 1.0;
  s.tolerance = 1e-13;
  GeneralizedAlpha integrator(model, s);
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(model.nu);
  integrator.initialize(0, model.initial_q, model.initial_qd, u, nullptr);
  const double e0 = total_energy(model, data, model.initial_q, model.initial_qd);
  double worst = 0;
  while (integrator.time() < 10.0 - 1e-9) {
    integrator.step(10.0);
    if (integrator.steps() % 1000 == 0)
      worst = std::max(worst, std::abs(total_energy(model, data, integrator.q(), integrator.qd()) - e0));
  }
  // relative to the energy scale of the motion (the potential's swing, |e0| is near it)
  REQUIRE(worst / std::abs(e0) < 1e-8);
}

// Reference: numerical dissipation of generalized-alpha is positive for rho_inf < 1 (Chung &
// Hulbert 1993): the energy may only decrease, and stays within a percent at this step.
TEST_CASE("generalized-alpha with rho_inf = 0.8 dissipates, never creates, energy", "[integrators]") {
  const Model model = load_model("pendulum");
  Data data(model);
  GeneralizedAlphaSettings s;
  s.step = 1e-3;
  s.rho_infinity = 0.8;
  GeneralizedAlpha integrator(model, s);
  integrator.initialize(0, model.initial_q, model.initial_qd, Eigen::VectorXd::Zero(1), nullptr);
  const double e0 = total_energy(model, data, model.initial_q, model.initial_qd);
  while (integrator.time() < 5.0 - 1e-9) integrator.step(5.0);
  const double e1 = total_energy(model, data, integrator.q(), integrator.qd());
  REQUIRE(e1 <= e0 + 1e-12 * std::abs(e0));
  REQUIRE(std::abs(e1 - e0) < 1e-2 * std::abs(e0));
}

// Reference: CVODE at tight tolerances (a second, independent method); the trapezoidal rule is
// second order, so halving the step divides the error by about 4.
TEST_CASE("generalized-alpha converges at second order to the CVODE solution", "[integrators]") {
  const Model model = load_model("double_pendulum");
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(model.nu);
  Cvode reference(model, CvodeSettings{1e-12, 1e-14, 1000000});
  reference.initialize(0, model.initial_q, model.initial_qd, u, nullptr);
  reference.advance(1.0);
  double errors[2];
  for (int k = 0; k < 2; ++k) {
    GeneralizedAlphaSettings s;
    s.step = k == 0 ? 2e-3 : 1e-3;
    s.rho_infinity = 0.9;
    GeneralizedAlpha integrator(model, s);
    integrator.initialize(0, model.initial_q, model.initial_qd, u, nullptr);
    while (integrator.time() < 1.0 - 1e-12) integrator.step(1.0);
    errors[k] = (integrator.q() - reference.q()).cwiseAbs().maxCoeff();
  }
  REQUIRE(errors[1] < 1e-4);
  REQUIRE(errors[0] / errors[1] == Approx(4.0).epsilon(0.15));
}

// Reference: conservation of energy; BDF is not symplectic, so this checks accuracy.
TEST_CASE("CVODE at tight tolerances conserves the double pendulum's energy over 10 s", "[integrators]") {
  const Model model = load_model("double_pendulum");
  Data data(model);
  Cvode integrator(model, CvodeSettings{1e-12, 1e-14, 10000000});
  integrator.initialize(0, model.initial_q, model.initial_qd, Eigen::VectorXd::Zero(model.nu), nullptr);
  const double e0 = total_energy(model, data, model.initial_q, model.initial_qd);
  double worst = 0;
  for (int k = 1; k <= 100; ++k) {
    integrator.advance(0.1 * k);
    worst = std::max(worst, std::abs(total_energy(model, data, integrator.q(), integrator.qd()) - e0));
  }
  REQUIRE(worst / std::abs(e0) < 1e-8);
}

// Reference: a failure must say so with the time and state (here a step far too large for the
// Newton iteration to converge in one iteration).
TEST_CASE("a Newton failure raises IntegrationFailure naming the time", "[integrators]") {
  const Model model = load_model("double_pendulum");
  GeneralizedAlphaSettings s;
  s.step = 0.5;
  s.max_iterations = 1;
  GeneralizedAlpha integrator(model, s);
  integrator.initialize(0, model.initial_q, model.initial_qd, Eigen::VectorXd::Zero(model.nu), nullptr);
  try {
    integrator.step();
    FAIL("the step should have failed");
  } catch (const IntegrationFailure& e) {
    REQUIRE(std::string(e.what()).find("t = 0") != std::string::npos);
    REQUIRE(std::string(e.what()).find("theta1=") != std::string::npos);
  }
}
