// The committed generated/ code is what the generator makes now, and generation is deterministic.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <vector>

#include <unistd.h>

#include "core/model.hpp"
#include "core/registry.hpp"
#include "generate.hpp"
#include "linear/modes.hpp"
#include "loader.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {
std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST_CASE("generated/ is fresh and generating twice gives identical bytes", "[codegen]") {
  const fs::path source(ROBOMILL_SOURCE_DIR);
  int models = 0;
  for (const auto& entry : fs::directory_iterator(source / "models")) {
    if (entry.path().extension() != ".toml") continue;
    ++models;
    const auto first = robomill::gen::generate_model(entry.path().string());  // for name and hash
    // The generator runs as the build runs it (two translation units), in a process of its own, twice.
    const std::vector<std::string> names = {first.name + ".cpp", first.name + "_2.cpp"};
    const fs::path dir = fs::temp_directory_path() / ("robomill_codegen_test_" + std::to_string(::getpid()));
    robomill::test::remove_at_exit(dir);  // also when a REQUIRE below ends the test early
    std::vector<std::string> outputs[2];
    for (int k = 0; k < 2; ++k) {
      const auto r = robomill::test::run_command(std::string(ROBOMILL_GEN) + " " + entry.path().string() +
                                                 " --units 2 --quiet --out " + (dir / std::to_string(k)).string());
      REQUIRE(r.exit_code == 0);
      for (const auto& name : names) outputs[k].push_back(read(dir / std::to_string(k) / name));
    }
    fs::remove_all(dir);
    INFO(entry.path().filename().string());
    REQUIRE(!outputs[0][0].empty());
    REQUIRE(outputs[0] == outputs[1]);
    INFO("stale: run `cmake --build build --target update-generated` and commit generated/");
    for (size_t u = 0; u < names.size(); ++u) {
      const fs::path committed = source / "generated" / names[u];
      INFO(names[u]);
      REQUIRE(fs::exists(committed));
      REQUIRE(read(committed) == outputs[0][u]);
    }
    // the one-unit generation is the same code: its main file holds every part
    REQUIRE(first.parts.empty());
    // the header names the model, its hash, the generator version, the DOF and the operation count
    REQUIRE(first.code.find("model file sha256: " + first.hash) != std::string::npos);
    REQUIRE(first.code.find("degrees of freedom: " + std::to_string(first.dof)) != std::string::npos);
    REQUIRE(first.code.find("operation count per evaluation") != std::string::npos);
  }
  REQUIRE(models >= 3);
}

// GiNaC's own C printers lose divisions in negative powers and print Pi as a name: ours must not.
TEST_CASE("generated code has no pow() for small integer powers and no symbolic constants", "[codegen]") {
  const fs::path source(ROBOMILL_SOURCE_DIR);
  const auto r = robomill::gen::generate_model((source / "models" / "planar3r_rigid.toml").string());
  REQUIRE(r.code.find("pow(") == std::string::npos);
  REQUIRE(r.code.find("Pi") == std::string::npos);
}

// Reference: the shipped planar3r_flexible, whose Jacobians are exact tangent (forward-mode) code.
// The same model generated with central differences of its dynamics() (what models above 100
// coordinates get) must agree to the differences' truncation and round-off, and give the same
// clamped natural frequencies: the stiffness `modes` reads is the Jacobian.
TEST_CASE("central-difference Jacobians equal the tangent code, and give the same modes", "[codegen][jacobians]") {
  using namespace robomill;
  const auto cache = test::scratch_dir("difference_jacobians");
  ::setenv("ROBOMILL_CACHE", cache.c_str(), 1);
  const std::string file = std::string(ROBOMILL_SOURCE_DIR) + "/models/planar3r_flexible.toml";
  CompileOptions options;
  options.optimize = false;
  options.jacobians = gen::JacobianMethod::differences;
  const auto compiled = compile_model_file(file, false, options);
  REQUIRE(read(compiled.library.substr(0, compiled.library.rfind('/')) + "/planar3r_flexible.cpp")
              .find("central differences of dynamics()") != std::string::npos);
  Model differences = load_model_library(compiled.library);
  Model tangent = load_model("planar3r_flexible");
  for (Model* m : {&differences, &tangent}) set_parameter(*m, "g", 9.81);
  Data a(differences), b(tangent);
  auto relative = [](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    return (x - y).cwiseAbs().maxCoeff() / std::max(1e-300, y.cwiseAbs().maxCoeff());
  };
  std::mt19937 rng(3);
  double worst = 0;
  for (int trial = 0; trial < 20; ++trial) {
    // joint angles anywhere; beam coordinates at deflections a load gives (0.1 mm, 0.1 mrad): at
    // 0.3 m the elastic forces reach 1e9 N and their round-off swamps the rate columns
    const int n = tangent.nq;
    Eigen::VectorXd q = tangent.initial_q + test::random_vector(rng, n, 1e-4);
    Eigen::VectorXd qd = test::random_vector(rng, n, 1e-2);
    for (int i = 0; i < 3; ++i) q[i] = test::random_vector(rng, 1, 2.0)[0], qd[i] = test::random_vector(rng, 1, 1.0)[0];
    const Eigen::VectorXd qdd = test::random_vector(rng, n, 2.0);
    const Eigen::VectorXd u = test::random_vector(rng, tangent.nu, 5.0);
    compute_jacobians(differences, a, 0.2, q, qd, qdd, u);
    compute_jacobians(tangent, b, 0.2, q, qd, qdd, u);
    for (auto [x, y] : {std::pair{&a.dforces_dq, &b.dforces_dq}, {&a.dforces_dqd, &b.dforces_dqd},
                        {&a.dMqdd_dq, &b.dMqdd_dq}, {&a.dforces_du, &b.dforces_du}})
      worst = std::max(worst, relative(*x, *y));
  }
  WARN("central differences against tangent code: largest relative difference " << worst);
  CHECK(worst < 1e-7);

  const std::vector<std::string> clamp = {"q0", "q1", "q2"};
  double frequency_error = 0;
  LinearSystem la(differences, clamp), lb(tangent, clamp);
  linearize(differences, a, la, differences.initial_q, Eigen::VectorXd::Zero(differences.nu));
  linearize(tangent, b, lb, tangent.initial_q, Eigen::VectorXd::Zero(tangent.nu));
  Modes ma(la), mb(lb);
  compute_modes(la, ma);
  compute_modes(lb, mb);
  for (int k = 0; k < mb.frequencies_hz.size(); ++k)
    frequency_error = std::max(frequency_error, std::abs(ma.frequencies_hz[k] / mb.frequencies_hz[k] - 1));
  WARN("clamped frequencies: largest relative difference " << frequency_error);
  CHECK(frequency_error < 1e-9);
  ::unsetenv("ROBOMILL_CACHE");
  std::filesystem::remove_all(cache);
}

// Reference: libm's std::sin and std::cos. The generated code's own sin_of and cos_of (a range
// reduction by pi/2 in three parts, Taylor series on |r| <= pi/4), seen through the pendulum's
// bob at (L sin theta, -L cos theta) with L = 1 (products by 1 are exact): within 2 ulp of 1 at
// random angles, at multiples of pi/2 and next to them (the reduction's hard cases), up to the
// 8e5 rad where they hand over to libm, and beyond.
TEST_CASE("generated sin and cos equal libm's to 2 ulp at any angle", "[codegen]") {
  using namespace robomill;
  Model model = load_model("pendulum");
  set_parameter(model, "L", 1.0);
  REQUIRE(model.nframes > 0);
  Data data(model);
  std::vector<double> angles = {0.0, -0.0, 1e-300, 5e-324, 0.785398163397448, 0.7853981633974484, 1e5, -7.99999e5,
                                8e5, 1e6, -3e7, 1e300};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> near(-4.0, 4.0), far(-8e5, 8e5), unit(-1.0, 1.0);
  for (int k = 0; k < 20000; ++k) angles.push_back(k % 2 ? near(rng) : far(rng));
  for (int k = -2000; k <= 2000; ++k) {
    const double x = k * (M_PI / 2) * (k % 7 == 0 ? 300.0 : 1.0);
    angles.insert(angles.end(), {x, std::nextafter(x, 1e9), std::nextafter(x, -1e9), x + 1e-9 * unit(rng)});
  }
  double worst = 0, worst_angle = 0;
  for (double x : angles) {
    compute_frames(model, data, 0.0, Eigen::VectorXd::Constant(1, x));
    const double e = std::max(std::abs(data.frame_position(0, 0) - std::sin(x)),
                              std::abs(-data.frame_position(1, 0) - std::cos(x)));
    if (e > worst) worst = e, worst_angle = x;
  }
  INFO("worst difference " << worst << " at " << worst_angle << " rad, " << angles.size() << " angles");
  CHECK(worst <= 2 * std::numeric_limits<double>::epsilon());
  // and the generated code calls libm's only there, past 8e5 rad
  const auto r = gen::generate_model(std::string(ROBOMILL_SOURCE_DIR) + "/models/planar3r_rigid.toml");
  auto count = [&](const std::string& what) {
    size_t n = 0;
    for (size_t at = r.code.find(what); at != std::string::npos; at = r.code.find(what, at + 1)) ++n;
    return n;
  };
  CHECK(count("std::sin(") == 1);
  CHECK(count("std::cos(") == 1);
  CHECK(count("sin_of(q") >= 3);
}

// Reference: Eigen's LDL^T with pivoting of the generated M, solved for the generated f (a second
// method for the same qdd). forward_dynamics' straight-line L D L^T without pivoting, on every
// shipped model of at most forward_dynamics_max_coordinates coordinates, the spatial 6R and the
// imported iiwa, at 100 random states each: the same qdd to round-off of M's conditioning, and
// a residual M qdd - f at round-off of its terms (backward error, whatever the conditioning).
TEST_CASE("forward_dynamics equals a pivoting LDLT of M and f at 100 random states", "[codegen][forward]") {
  using namespace robomill;
  const auto cache = test::scratch_dir("forward_dynamics");
  ::setenv("ROBOMILL_CACHE", cache.c_str(), 1);
  std::vector<Model> models;
  for (const auto& name : shipped_model_names()) models.push_back(load_model(name));
  for (const char* file : {"/tests/models/spatial6r_rigid.toml", "/tests/models/iiwa_simplified.toml"})
    models.push_back(load_model(std::string(ROBOMILL_SOURCE_DIR) + file));
  int with_entry = 0;
  for (const Model& model : models) {
    INFO(model.name << ", " << model.nq << " coordinates");
    REQUIRE((model.functions.forward_dynamics != nullptr) == (model.nq <= gen::forward_dynamics_max_coordinates));
    if (!model.functions.forward_dynamics) continue;
    ++with_entry;
    Data a(model), b(model);
    std::mt19937 rng(5);
    double worst = 0, worst_residual = 0;
    for (int trial = 0; trial < 100; ++trial) {
      // rigid and joint-compliant robots anywhere, flexible ones about their initial state
      const bool rigid = model.nq <= 12;
      const Eigen::VectorXd q = model.initial_q + test::random_vector(rng, model.nq, rigid ? 3.0 : 0.3);
      const Eigen::VectorXd qd = test::random_vector(rng, model.nq, rigid ? 2.0 : 1.0);
      const Eigen::VectorXd u = test::random_vector(rng, model.nu, 5.0);
      CHECK_FALSE(compute_forward_dynamics(model, a, 0.2, q, qd, u));
      compute_dynamics(model, b, 0.2, q, qd, u);
      const Eigen::VectorXd reference = b.mass_matrix.ldlt().solve(b.forces);
      const double condition = b.mass_matrix.norm() * b.mass_matrix.inverse().norm();
      worst = std::max(worst, (a.acceleration - reference).norm() / (reference.norm() * condition));
      const Eigen::VectorXd residual = b.mass_matrix * a.acceleration - b.forces;
      worst_residual = std::max(worst_residual, residual.norm() / (b.mass_matrix.norm() * a.acceleration.norm() +
                                                                   b.forces.norm()));
    }
    INFO("qdd against the pivoting LDLT, relative to M's condition number: " << worst
         << "; residual: " << worst_residual);
    CHECK(worst < 1e-14);
    CHECK(worst_residual < 1e-14);
  }
  CHECK(with_entry >= 5);
  ::unsetenv("ROBOMILL_CACHE");
  std::filesystem::remove_all(cache);
}
