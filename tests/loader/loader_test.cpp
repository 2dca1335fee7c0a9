// A model file outside models/ reaches the runtime through `robomill compile`: generated,
// compiled by the system compiler into a shared library cached by hash, and loaded.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <unistd.h>

#include "loader.hpp"
#include "test_support.hpp"

using namespace robomill;
namespace fs = std::filesystem;

// Reference: the same model compiled into robomill (a second build route of the same equations).
TEST_CASE("a model file compiled on first use equals the shipped model", "[registry]") {
  const fs::path cache = robomill::test::scratch_dir("registry_cache");
  ::setenv("ROBOMILL_CACHE", cache.c_str(), 1);
  const std::string file = std::string(ROBOMILL_SOURCE_DIR) + "/models/double_pendulum.toml";
  const CompiledModel first = compile_model_file(file);
  REQUIRE_FALSE(first.cached);
  REQUIRE(compile_model_file(file).cached);
  Model loaded = load_model(file), shipped = load_model("double_pendulum");
  REQUIRE(loaded.source_hash == shipped.source_hash);
  Data a(loaded), b(shipped);
  Eigen::VectorXd q(2), qd(2), u(2);
  q << 0.3, -1.1;
  qd << 0.7, 0.2;
  u << 0.5, -0.25;
  compute_dynamics(loaded, a, 0, q, qd, u);
  compute_dynamics(shipped, b, 0, q, qd, u);
  REQUIRE(a.mass_matrix == b.mass_matrix);
  REQUIRE(a.forces == b.forces);
  ::unsetenv("ROBOMILL_CACHE");
  fs::remove_all(cache);
}

