// The committed generated/ code is what the generator makes now, and generation is deterministic.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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
