// The fixed-step generalized-alpha integrator against conservation laws and a second method.
#include <catch2/catch.hpp>

#include "core/registry.hpp"
#include "integrators/cvode.hpp"
#include "integrators/generalized_alpha.hpp"
#include "milling/lobes.hpp"
#include "milling/modal_tool.hpp"

#include <algorithm>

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

namespace {
// A spring on the modal tool's x and y (u = -K q) that offers no Jacobian: the Newton matrix
// lacks K, so the iteration is a fixed point whose error grows by dq K / (m + dq k) per iteration,
// dq = beta h^2 (trapezoidal rule: h^2 / 4). Optionally a sample event every `period` s; it
// records the times of the accepted steps.
struct HiddenSpring : InputProvider {
  double K = 0, period = 0;
  std::vector<double> accepted;
  void evaluate(double, const Eigen::VectorXd& q, const Eigen::VectorXd&, Eigen::VectorXd& u) override {
    u[0] = -K * q[0], u[1] = -K * q[1];
  }
  void accept(double t, const Eigen::VectorXd&, const Eigen::VectorXd&) override { accepted.push_back(t); }
  double next_event_time(double t) const override {
    return period > 0 ? period * (std::floor(t / period + 1e-9) + 1) : 1e300;
  }
};
struct SpringRun {
  Eigen::VectorXd q, qd;
  long steps = 0, recovered = 0, substeps = 0;
  std::vector<double> accepted;
};
SpringRun run_spring(double step, double K, double period, double t_end, int max_halvings = 6) {
  milling::ModalDynamics md;
  md.x = {milling::mode_from_mass(10, 0, 1.0)};
  md.y = {milling::mode_from_mass(10, 0, 1.0)};
  const Model model = milling::make_modal_tool_model(md);
  GeneralizedAlphaSettings s;
  s.step = step;
  s.rho_infinity = 1.0;
  s.max_halvings = max_halvings;
  HiddenSpring spring;
  spring.K = K, spring.period = period;
  GeneralizedAlpha integrator(model, s);
  Eigen::VectorXd q0(2), qd0 = Eigen::VectorXd::Zero(2);
  q0 << 1e-3, -0.5e-3;
  integrator.initialize(0, q0, qd0, Eigen::VectorXd::Zero(model.nu), &spring);
  while (integrator.time() < t_end - 1e-12) integrator.step(t_end);
  return {integrator.q(), integrator.qd(), integrator.steps(), integrator.recovered_steps(), integrator.substeps(),
          spring.accepted};
}
}  // namespace

// Reference: the same run at half the step, which needs no recovery (and takes the very steps the
// recovered run falls back on). With h = 1 ms the hidden spring's fixed point grows errors by
// 1.2 per iteration: the full step cannot converge; at h / 2 they shrink by 0.3.
TEST_CASE("a step whose Newton iteration fails is completed by sub-steps", "[integrators]") {
  const double h = 1e-3, m = 1, k = m * std::pow(2 * M_PI * 10, 2), dq = h * h / 4;
  const double K = 1.2 * (m + dq * k) / dq;  // growth 1.2 at h
  CHECK(dq / 4 * K / (m + dq / 4 * k) < 0.31);
  // the full step alone fails
  CHECK_THROWS_AS(run_spring(h, K, 0, 0.05, 0), IntegrationFailure);
  for (double period : {0.0, 2.5e-3}) {  // without events, and with a sample every 2.5 steps
    SECTION(period > 0 ? "with sample events" : "no events") {
      const SpringRun recovered = run_spring(h, K, period, 0.2), reference = run_spring(h / 2, K, period, 0.2);
      CHECK(reference.recovered == 0);
      // every full step (not the half steps up to a sample) needed two sub-steps
      CHECK(recovered.recovered == (period > 0 ? 160 : 200));
      CHECK(recovered.substeps == 2 * recovered.recovered);
      CHECK(recovered.steps == reference.steps);
      REQUIRE(recovered.accepted.size() == reference.accepted.size());
      for (size_t i = 0; i < reference.accepted.size(); ++i)
        CHECK(recovered.accepted[i] == Approx(reference.accepted[i]).margin(1e-12));
      CHECK((recovered.q - reference.q).norm() <= 1e-12 * reference.q.norm() + 1e-15);
      CHECK((recovered.qd - reference.qd).norm() <= 1e-12 * reference.qd.norm() + 1e-15);
      if (period > 0)  // the steps end on every sample time
        for (int n = 1; n <= 80; ++n)
          CHECK(std::any_of(recovered.accepted.begin(), recovered.accepted.end(),
                            [&](double t) { return std::abs(t - n * period) < 1e-12; }));
    }
  }
}

// Reference: the message must say that the smallest sub-step failed too. With growth 20 per
// iteration at h, the sub-steps of h / 2 and h / 4 diverge too (5 and 1.25).
TEST_CASE("a step that fails down to the smallest sub-step stops the run and says so", "[integrators]") {
  const double h = 1e-3, m = 1, k = m * std::pow(2 * M_PI * 10, 2), dq = h * h / 4;
  const double K = 20 * (m + dq * k) / dq;
  try {
    run_spring(h, K, 0, 0.01, 2);
    FAIL("the run should have failed");
  } catch (const IntegrationFailure& e) {
    const std::string what = e.what();
    INFO(what);
    CHECK(what.find("did not converge") != std::string::npos);
    CHECK(what.find("sub-steps down to 0.00025 s (1/4 of it)") != std::string::npos);
    CHECK(e.time == 0);
  }
  // with three halvings h / 8 converges (growth 0.31)
  CHECK(run_spring(h, K, 0, 0.01, 3).recovered == 10);
}
