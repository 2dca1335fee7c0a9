// tools/paper_measures.py: the model numbers the paper report states, against closed forms.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {
robomill::test::CommandResult run_python(const std::string& name, const std::string& script) {
  const fs::path dir = robomill::test::scratch_dir(name);
  std::ofstream(dir / "script.py") << "import sys; sys.path.insert(0, sys.argv[1]); import paper_measures as pm\n"
                                   << script;
  auto r = robomill::test::run_command(std::string("'") + ROBOMILL_PYTHON + "' '" + (dir / "script.py").string() +
                                       "' '" + ROBOMILL_SOURCE_DIR + "/tools' '" + ROBOMILL_CLI + "'");
  fs::remove_all(dir);
  return r;
}
}  // namespace

TEST_CASE("the report's joint crossover is that of a P loop on the DC motor in closed form", "[tools][report]") {
  // Reference: closed form. With ki = kd = 0 the open loop is kp (Km/Ra) / (s (J s + Km Kb/Ra)),
  // and |L(jw)| = 1 at w^2 = (-b^2 + sqrt(b^4 + 4 J^2 g^2)) / (2 J^2), g = kp Km/Ra, b = Km Kb/Ra.
  const auto r = run_python("paper_measures_crossover",
                            "par = dict(Km=0.77, Kb=0.77, Ra=0.17)\n"
                            "g = dict(kp=[19.62, 5.45], ki=[0.0, 0.0], kd=[0.0, 0.0], derivative_cutoff=[0.0, 0.0])\n"
                            "print(*pm.joint_crossovers([206.0, 35.8], par, g))\n");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  double f0 = 0, f1 = 0;
  REQUIRE(std::sscanf(r.output.c_str(), "%lf %lf", &f0, &f1) == 2);
  const double b = 0.77 * 0.77 / 0.17;
  auto crossover = [&](double kp, double J) {
    const double g = kp * 0.77 / 0.17;
    return std::sqrt((-b * b + std::sqrt(b * b * b * b + 4 * J * J * g * g)) / (2 * J * J)) / (2 * M_PI);
  };
  CHECK(f0 == Approx(crossover(19.62, 206.0)).epsilon(1e-9));
  CHECK(f1 == Approx(crossover(5.45, 35.8)).epsilon(1e-9));
}

TEST_CASE("the report's static compliance from modes is the cantilever's tip deflection", "[tools][report]") {
  // Reference: P L^3 / (3 E I), exact for the one cubic beam element of models/cantilever_beam.toml
  // (L = 1 m, E = 2.1e11 Pa, I = 2.8125e-5 m^4): the sum over its mass-normalized modes of
  // motion^2 / omega^2 at the tip, in y (and z).
  const auto r = run_python("paper_measures_compliance",
                            "m = pm.modes(sys.argv[2], 'cantilever_beam', frame='tip')\n"
                            "print(pm.static_compliance(m, 1), pm.first_in_plane(m))\n");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  double cy = 0, first = 0;
  REQUIRE(std::sscanf(r.output.c_str(), "%lf %lf", &cy, &first) == 2);
  CHECK(cy == Approx(1.0 / (3 * 2.1e11 * 2.8125e-5)).epsilon(1e-6));
  // the lowest bending frequency, 3.53273 / L^2 sqrt(E I / (rho A)) / (2 pi) for one element
  CHECK(first == Approx(3.53273 * std::sqrt(2.1e11 * 2.8125e-5 / (7800 * 0.015)) / (2 * M_PI)).epsilon(1e-4));
}

TEST_CASE("the report's servo stiffness is the joint springs seen through the planar Jacobian", "[tools][report]") {
  // Reference: hand arithmetic. Joint springs k = (1, 2, 5) N m/rad and the Jacobian (rows x, y,
  // rz) of an arm with link 1 along y and link 2 along -x (1 m each), the third joint at the tool:
  // J = [-1 -1 0; 1 0 0; 1 1 1]. With the tool's rotation free the x-y compliance is the x-y block
  // of J K^-1 J^T, [[3/2, -1], [-1, 1]]; its inverse [[2, 2], [2, 3]] has the eigenvalues
  // (5 -+ sqrt(17)) / 2 and 3 N/m in y.
  const auto r = run_python("paper_measures_stiffness",
                            "J = [[-1, -1, 0], [1, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [1, 1, 1]]\n"
                            "print(*pm.task_stiffness(J, [1.0, 2.0, 5.0]))\n");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  double lo = 0, hi = 0, yy = 0;
  REQUIRE(std::sscanf(r.output.c_str(), "%lf %lf %lf", &lo, &hi, &yy) == 3);
  CHECK(lo == Approx((5 - std::sqrt(17.0)) / 2).epsilon(1e-12));
  CHECK(hi == Approx((5 + std::sqrt(17.0)) / 2).epsilon(1e-12));
  CHECK(yy == Approx(3.0).epsilon(1e-12));
}
