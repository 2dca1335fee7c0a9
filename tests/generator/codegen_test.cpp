// The committed generated/ code is what the generator makes now, and generation is deterministic.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "generate.hpp"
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
    // The generator runs as the build runs it, in a process of its own, twice.
    const auto first = robomill::gen::generate_model(entry.path().string());  // for name and hash
    const fs::path dir = fs::temp_directory_path() / ("robomill_codegen_test_" + std::to_string(::getpid()));
    std::string outputs[2];
    for (int k = 0; k < 2; ++k) {
      const auto r = robomill::test::run_command(std::string(ROBOMILL_GEN) + " " + entry.path().string() +
                                                 " --quiet --out " + (dir / std::to_string(k)).string());
      REQUIRE(r.exit_code == 0);
      outputs[k] = read(dir / std::to_string(k) / (first.name + ".cpp"));
    }
    fs::remove_all(dir);
    INFO(entry.path().filename().string());
    REQUIRE(!outputs[0].empty());
    REQUIRE(outputs[0] == outputs[1]);
    const fs::path committed = source / "generated" / (first.name + ".cpp");
    INFO("stale: run `cmake --build build --target update-generated` and commit generated/");
    REQUIRE(fs::exists(committed));
    REQUIRE(read(committed) == outputs[0]);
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
