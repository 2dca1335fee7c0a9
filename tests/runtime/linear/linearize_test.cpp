// Linearization of hand-written models whose linear matrices are known in closed form:
// the 2-DOF chain (M = diag(m1, m2), K = [k1+k2, −k2; −k2, k2], C likewise; Rao, Mechanical
// Vibrations, §5.3) and the pendulum (K = m g L cos θ0 from d/dθ of the gravity torque).
#include "linear/linearize.hpp"

#include <catch2/catch.hpp>

#include <cmath>

#include "core/error.hpp"
#include "test_models.hpp"

using namespace robomill;

TEST_CASE("linearize: 2-DOF chain gives its textbook M, C, K", "[linear]") {
  Model model = make_model(test_models::chain2::desc());
  Data data(model);
  LinearSystem lin(model, {});
  REQUIRE(lin.size() == 2);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2), u(0);
  linearize(model, data, lin, q, u);
  const double m1 = 2, m2 = 1, k1 = 3000, k2 = 1000, c1 = 4, c2 = 1.5;  // the model's defaults
  Eigen::Matrix2d M, K, C;
  M << m1, 0, 0, m2;
  K << k1 + k2, -k2, -k2, k2;
  C << c1 + c2, -c2, -c2, c2;
  CHECK((lin.M - M).norm() == 0);
  CHECK((lin.K - K).norm() == 0);
  CHECK((lin.C - C).norm() == 0);
  CHECK(lin.residual.norm() == 0);

  // Off equilibrium the residual is the static force f = −K q.
  q << 0.01, -0.02;
  linearize(model, data, lin, q, u);
  CHECK((lin.residual + K * q).norm() == Approx(0).margin(1e-12));
}

TEST_CASE("linearize: clamped coordinates are removed", "[linear]") {
  // With x1 held, m2 hangs on k2 alone: M = m2, K = k2, C = c2.
  Model model = make_model(test_models::chain2::desc());
  Data data(model);
  LinearSystem lin(model, {"x1"});
  REQUIRE(lin.size() == 1);
  CHECK(lin.retained == std::vector<int>{1});
  CHECK(lin.clamped == std::vector<int>{0});
  linearize(model, data, lin, Eigen::VectorXd::Zero(2), Eigen::VectorXd(0));
  CHECK(lin.M(0, 0) == 1.0);
  CHECK(lin.K(0, 0) == 1000.0);
  CHECK(lin.C(0, 0) == 1.5);

  Eigen::MatrixXd jxy(2, 1);
  frame_jacobian_xy(model, data, lin, model.output_index("mass2"), jxy);
  CHECK(jxy(0, 0) == 1.0);
  CHECK(jxy(1, 0) == 0.0);
  frame_jacobian_xy(model, data, lin, model.output_index("mass1"), jxy);
  CHECK(jxy.norm() == 0.0);  // mass 1 does not move with x2
}

TEST_CASE("linearize: pendulum stiffness, residual and input", "[linear]") {
  Model model = make_model(test_models::pendulum::desc());
  Data data(model);
  LinearSystem lin(model, {});
  const double m = 1.5, L = 0.8, g = 9.81, th = 0.4;
  Eigen::VectorXd q(1), u = Eigen::VectorXd::Zero(1);
  q << th;
  linearize(model, data, lin, q, u);
  CHECK(lin.M(0, 0) == Approx(m * L * L));
  CHECK(lin.K(0, 0) == Approx(m * g * L * std::cos(th)));
  CHECK(lin.residual(0) == Approx(-m * g * L * std::sin(th)));
  // Held by the static torque m g L sin θ0 the configuration is an equilibrium.
  u << m * g * L * std::sin(th);
  linearize(model, data, lin, q, u);
  CHECK(lin.residual(0) == Approx(0).margin(1e-12));

  // Bob Jacobian: d/dθ (L sin θ, −L cos θ) = (L cos θ, L sin θ).
  Eigen::MatrixXd jxy(2, 1);
  frame_jacobian_xy(model, data, lin, 0, jxy);
  CHECK(jxy(0, 0) == Approx(L * std::cos(th)));
  CHECK(jxy(1, 0) == Approx(L * std::sin(th)));
}

TEST_CASE("linearize: bad input is a UserError", "[linear]") {
  Model model = make_model(test_models::chain2::desc());
  Data data(model);
  CHECK_THROWS_AS(LinearSystem(model, {"x3"}), UserError);
  CHECK_THROWS_AS(LinearSystem(model, {"x1", "x1"}), UserError);
  CHECK_THROWS_AS(LinearSystem(model, {"x1", "x2"}), UserError);
  LinearSystem lin(model, {});
  CHECK_THROWS_AS(linearize(model, data, lin, Eigen::VectorXd::Zero(3), Eigen::VectorXd(0)),
                  UserError);
  Eigen::VectorXd q(2);
  q << 0, std::nan("");
  CHECK_THROWS_AS(linearize(model, data, lin, q, Eigen::VectorXd(0)), UserError);
  Eigen::MatrixXd jxy(2, 2);
  CHECK_THROWS_AS(frame_jacobian_xy(model, data, lin, 5, jxy), UserError);
}
