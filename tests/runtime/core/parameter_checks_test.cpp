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

// Reference: the central inertia of a mass distribution has principal moments (eigenvalues, by
// Eigen's self-adjoint eigensolver, independent of the closed form checked) >= 0 with the largest
// at most the sum of the other two; a point mass (all zero) and a thin rod (0, J, J) are on the bound.
TEST_CASE("the inertia check agrees with the eigenvalues on random tensors", "[parameter_checks]") {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  int accepted_count = 0;
  for (int k = 0; k < 4000; ++k) {
    const double v[6] = {u(rng) + 0.5, u(rng) + 0.5, u(rng) + 0.5, 0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng)};
    Eigen::Matrix3d I;
    I << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
    const Eigen::Vector3d e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();  // ascending
    const double margin = std::min(e[0], e[0] + e[1] - e[2]);
    if (std::abs(margin) < 1e-4) continue;  // on the boundary the tolerance decides
    const bool accepted = check_violation(ROBOMILL_CHECK_INERTIA, v, v).empty();
    CHECK(accepted == (margin > 0));
    double moments[3];
    principal_moments(v, moments);
    CHECK(moments[0] == Approx(e[2]).margin(1e-12));
    CHECK(moments[1] == Approx(e[1]).margin(1e-12));
    CHECK(moments[2] == Approx(e[0]).margin(1e-12));
    accepted_count += accepted;
  }
  CHECK(accepted_count > 200);  // both outcomes were exercised
  CHECK(accepted_count < 3800);
  const double point_mass[6] = {0, 0, 0, 0, 0, 0}, rod[6] = {0, 2, 2, 0, 0, 0}, disc[6] = {1, 1, 2, 0, 0, 0},
               axis_only[6] = {0, 0, 2, 0, 0, 0}, negative[6] = {1, 1, -1, 0, 0, 0};
  CHECK(check_violation(ROBOMILL_CHECK_INERTIA, point_mass, point_mass).empty());
  CHECK(check_violation(ROBOMILL_CHECK_INERTIA, rod, rod).empty());
  CHECK(check_violation(ROBOMILL_CHECK_INERTIA, disc, disc).empty());
  CHECK(check_violation(ROBOMILL_CHECK_INERTIA, axis_only, axis_only).find("violates the triangle inequality") == 0);
  CHECK(check_violation(ROBOMILL_CHECK_INERTIA, negative, negative).find("has a negative principal moment -1") == 0);
}

// Reference: Cholesky exists iff M is positive definite (Eigen's LLT on the same matrices).
TEST_CASE("singular_coordinate finds the first dependent coordinate of M", "[parameter_checks]") {
  bool zero = false;
  const double pd[4] = {2, 1, 1, 2}, dependent[4] = {1, 2, 2, 4}, empty_second[4] = {1, 0, 0, 0};
  CHECK(singular_coordinate(pd, 2, zero) == -1);
  CHECK(singular_coordinate(dependent, 2, zero) == 1);
  CHECK_FALSE(zero);
  CHECK(singular_coordinate(empty_second, 2, zero) == 1);
  CHECK(zero);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 200; ++k) {
    Eigen::Matrix3d A;
    for (int i = 0; i < 9; ++i) A(i) = u(rng);
    Eigen::Matrix3d M = A * A.transpose();
    if (k % 2) M.col(2) = M.row(2) = Eigen::RowVector3d(M(0, 0) + M(1, 0), M(0, 1) + M(1, 1), 0);  // rank-deficient: q2 = q0 + q1
    if (k % 2) M(2, 2) = M(0, 0) + 2 * M(0, 1) + M(1, 1);
    const bool definite = Eigen::LLT<Eigen::Matrix3d>(M).info() == Eigen::Success &&
                          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(M).eigenvalues()[0] > 1e-9 * M.trace();
    CHECK((singular_coordinate(M.data(), 3, zero) < 0) == definite);
  }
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
  CHECK(check_violation(ROBOMILL_CHECK_NONNEGATIVE, &minus, &one) == "must not be negative");
  CHECK(check_violation(ROBOMILL_CHECK_NONNEGATIVE, &zero, &one).empty());
  CHECK(check_violation(ROBOMILL_CHECK_GAIN, &zero, &one).find("must not be zero") == 0);
  CHECK(check_violation(ROBOMILL_CHECK_GAIN, &minus, &one).find("must stay positive") == 0);
  CHECK(check_violation(ROBOMILL_CHECK_SIGN, &zero, &one).empty());  // no friction: an idealization
  CHECK(check_violation(ROBOMILL_CHECK_SIGN, &minus, &one).find("is negative, positive at the model's defaults") == 0);
  CHECK(check_violation(ROBOMILL_CHECK_SIGN, &minus, &minus).empty());
  // a displacement warns when its sign differs from the defaults' (a zero default has no sign)
  CHECK(check_violation(ROBOMILL_CHECK_DIRECTION, &minus, &one).find("is negative, positive at the model's defaults") == 0);
  CHECK(check_violation(ROBOMILL_CHECK_DIRECTION, &minus, &minus).empty());
  CHECK(check_violation(ROBOMILL_CHECK_DIRECTION, &zero, &one).empty());
  CHECK(check_violation(ROBOMILL_CHECK_DIRECTION, &one, &zero).empty());
  CHECK(check_is_warning(ROBOMILL_CHECK_DIRECTION));
  CHECK_FALSE(check_is_warning(ROBOMILL_CHECK_NONNEGATIVE));
  CHECK_FALSE(check_is_warning(ROBOMILL_CHECK_POSITIVE));
}

TEST_CASE("shipped models: the values a run uses are checked, with where they were written", "[parameter_checks]") {
  const Model pendulum = load_model("pendulum");
  CHECK(refusal(pendulum, {}).empty());
  CHECK(refusal(pendulum, {{"m", -1}}).find("--set m: parameter m = -1 makes body 'bob' mass (pendulum.toml:") == 0);
  // mass 0 is legal for a body (a rotor), not where it leaves M singular
  CHECK(refusal(pendulum, {{"m", 0}}).find("--set m: parameter m = 0 makes the mass matrix of model pendulum singular at the "
                                          "initial state, which must be positive definite: coordinate 'theta' moves no mass") == 0);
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
  CHECK(refusal(rigid, {{"Kr", -1}}).find("must not be negative") != std::string::npos);  // an energy source
  CHECK(refusal(rigid, {{"Kr", 0}}).empty());
  // a motor written as an effort Km (U - Kb q_dot) / Ra: no torque constant, no back-EMF, the other sign
  CHECK(refusal(rigid, {{"Km", 0}}).find("the gain Km/Ra of input 'U0'") != std::string::npos);
  CHECK(refusal(rigid, {{"Km", -0.77}}).find("must stay positive") != std::string::npos);
  CHECK(refusal(rigid, {{"Kb", 0}}).find("the back-EMF damping") != std::string::npos);
  CHECK(refusal(rigid, {{"Kb", 1.5}, {"Km", 1.5}}).empty());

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
  for (int kind : {ROBOMILL_CHECK_POSITIVE, ROBOMILL_CHECK_NONZERO, ROBOMILL_CHECK_NONNEGATIVE, ROBOMILL_CHECK_DIRECTION,
                   ROBOMILL_CHECK_GAIN, ROBOMILL_CHECK_SIGN}) {
    CHECK(check_magnitude(kind, &big).empty());
    CHECK(check_magnitude(kind, &bigger).find("is more than 1e15 in magnitude") == 0);
    CHECK(check_magnitude(kind, &minus_bigger).find("is more than 1e15 in magnitude") == 0);
  }
  const double inertia[6] = {1, 1, 1, 0, 0, 2e15};
  CHECK(check_magnitude(ROBOMILL_CHECK_INERTIA, inertia).find("is more than 1e15") == 0);
}
