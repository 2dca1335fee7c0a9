// Parameter checks: what the model's structure asks of the parameter values a run uses.
#include <catch2/catch.hpp>
#include <Eigen/Eigenvalues>
#include <random>

#include "core/error.hpp"
#include "core/model.hpp"
#include "core/parameter_checks.hpp"
#include "core/registry.hpp"

using namespace robomill;

namespace {
std::string refusal(Model model, const std::vector<std::pair<std::string, double>>& values) {
  for (const auto& [name, v] : values) set_parameter(model, name, v, "--set " + name);
  try {
    check_parameter_values(model);
  } catch (const UserError& e) {
    CHECK(e.exit_code == 2);
    return e.what();
  }
  return "";
}
}  // namespace

// Reference: an inertia tensor is positive definite iff its smallest eigenvalue is positive
// (Eigen's self-adjoint eigensolver, a method independent of the leading-minors test checked).
TEST_CASE("the inertia check agrees with the eigenvalues on random tensors", "[parameter_checks]") {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  int definite = 0;
  for (int k = 0; k < 2000; ++k) {
    const double v[6] = {u(rng) + 0.5, u(rng) + 0.5, u(rng) + 0.5, 0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng)};
    Eigen::Matrix3d I;
    I << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
    const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues().minCoeff();
    if (std::abs(smallest) < 1e-9) continue;  // on the boundary round-off decides
    const bool accepted = check_violation(ROBOMILL_CHECK_INERTIA, v, v).empty();
    CHECK(accepted == (smallest > 0));
    definite += accepted;
  }
  CHECK(definite > 200);  // both outcomes were exercised
  CHECK(definite < 1800);
  const double point_mass[6] = {0, 0, 0, 0, 0, 0};
  CHECK(check_violation(ROBOMILL_CHECK_INERTIA, point_mass, point_mass).empty());
}

TEST_CASE("positive, denominator and warning checks", "[parameter_checks]") {
  const double one = 1, zero = 0, minus = -1, nan = std::nan(""), inf = INFINITY;
  CHECK(check_violation(ROBOMILL_CHECK_POSITIVE, &one, &one).empty());
  CHECK(check_violation(ROBOMILL_CHECK_POSITIVE, &zero, &one) == "must be positive");
  CHECK(check_violation(ROBOMILL_CHECK_POSITIVE, &nan, &one) == "must be a finite number");
  CHECK(check_violation(ROBOMILL_CHECK_POSITIVE, &inf, &one) == "must be a finite number");
  CHECK(check_violation(ROBOMILL_CHECK_NONZERO, &zero, &one).find("must not be zero") == 0);
  CHECK(check_violation(ROBOMILL_CHECK_NONZERO, &minus, &one).find("must stay positive") == 0);
  CHECK(check_violation(ROBOMILL_CHECK_NONZERO, &minus, &minus).empty());
  CHECK(!check_violation(ROBOMILL_CHECK_NONNEGATIVE, &minus, &one).empty());
  // a displacement warns when its sign differs from the defaults' (a zero default has no sign)
  CHECK(check_violation(ROBOMILL_CHECK_DIRECTION, &minus, &one).find("is negative, positive at the model's defaults") == 0);
  CHECK(check_violation(ROBOMILL_CHECK_DIRECTION, &minus, &minus).empty());
  CHECK(check_violation(ROBOMILL_CHECK_DIRECTION, &zero, &one).empty());
  CHECK(check_violation(ROBOMILL_CHECK_DIRECTION, &one, &zero).empty());
  CHECK(check_is_warning(ROBOMILL_CHECK_DIRECTION));
  CHECK(check_is_warning(ROBOMILL_CHECK_NONNEGATIVE));
  CHECK_FALSE(check_is_warning(ROBOMILL_CHECK_POSITIVE));
}

TEST_CASE("shipped models: the values a run uses are checked, with where they were written", "[parameter_checks]") {
  const Model pendulum = load_model("pendulum");
  CHECK(refusal(pendulum, {}).empty());
  CHECK(refusal(pendulum, {{"m", -1}}).find("--set m: parameter m = -1 makes body 'bob' mass (pendulum.toml:") == 0);
  CHECK(refusal(pendulum, {{"m", 0}}).find("which must be positive") != std::string::npos);
  CHECK(refusal(pendulum, {{"L", std::nan("")}}).find("--set L: parameter L = nan: a parameter must be a finite number") == 0);
  // finite but absurd: bounded at 1e15 in SI units, the bound itself legal
  CHECK(refusal(pendulum, {{"m", 1e300}}) ==
        "--set m: parameter m = 1e+300: a parameter is more than 1e15 in magnitude (SI units; E of steel is 2.1e11 Pa): "
        "a unit mistake?");
  CHECK(refusal(pendulum, {{"L", -1e16}}).find("--set L: parameter L = -1e+16: a parameter is more than 1e15") == 0);
  CHECK(refusal(pendulum, {{"m", 1e15}}).empty());

  const Model rigid = load_model("planar3r_rigid");
  CHECK(refusal(rigid, {{"Ra", 0}}).find("the denominator Ra") != std::string::npos);
  CHECK(refusal(rigid, {{"Ra", -0.17}}).find("must stay positive") != std::string::npos);
  CHECK(refusal(rigid, {{"Ra", 2.0}}).empty());
  CHECK(refusal(rigid, {{"Izz_case", -1}}).find("positive definite") != std::string::npos);
  CHECK(refusal(rigid, {{"Kr", -1}}).empty());  // a negative stiffness is told, not refused

  const Model flexible = load_model("planar3r_flexible");
  // the area m1/(rho L1) combines three parameters: each alone may move, the product must stay > 0
  CHECK(refusal(flexible, {{"m1", 50}, {"rho", 2700}}).empty());
  CHECK(refusal(flexible, {{"E", -2.1e11}}).find("beam 'beam1' young") != std::string::npos);
  CHECK(refusal(flexible, {{"Iyy2", 0}}).find("beam 'beam2' iyy") != std::string::npos);
  // each parameter within the bound, the quantity they make beyond it: the area m1 / (rho L1) =
  // 1e15 / (1e-3 * 1) = 1e18 m^2 (the reference: that arithmetic)
  const std::string area = refusal(flexible, {{"m1", 1e15}, {"rho", 1e-3}});
  CHECK(area.find("makes beam 'beam1' area") != std::string::npos);
  CHECK(area.find("= 1e+18, which is more than 1e15 in magnitude") != std::string::npos);
  // a quantity that is only warned of for its sign is refused for its size
  CHECK(refusal(rigid, {{"Kr", 1e15}}).empty());
  // a 1e15 m link is a legal parameter, but its bar's inertia m L^2 / 12 = 1.35e30 kg m^2 is not
  CHECK(refusal(rigid, {{"L3", 1e15}}).find("makes body 'link3' inertia") != std::string::npos);
}

TEST_CASE("the magnitude bound: every kind of check, the bound itself legal", "[parameter_checks]") {
  const double big = 1e15, bigger = 1.0000001e15, minus_bigger = -1.0000001e15;
  for (int kind : {ROBOMILL_CHECK_POSITIVE, ROBOMILL_CHECK_NONZERO, ROBOMILL_CHECK_NONNEGATIVE, ROBOMILL_CHECK_DIRECTION}) {
    CHECK(check_magnitude(kind, &big).empty());
    CHECK(check_magnitude(kind, &bigger).find("is more than 1e15 in magnitude") == 0);
    CHECK(check_magnitude(kind, &minus_bigger).find("is more than 1e15 in magnitude") == 0);
  }
  const double inertia[6] = {1, 1, 1, 0, 0, 2e15};
  CHECK(check_magnitude(ROBOMILL_CHECK_INERTIA, inertia).find("is more than 1e15") == 0);
}
