// The registry: shipped models by name; model files only through an installed model-file compiler.
#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "core/registry.hpp"
#include "loader.hpp"
#include "test_support.hpp"

#include <filesystem>
#include <fstream>

using namespace robomill;

TEST_CASE("an unknown model name is a clear error", "[registry]") {
  try {
    load_model("no_such_robot");
    FAIL("expected an error");
  } catch (const std::exception& e) {
    REQUIRE(std::string(e.what()).find("unknown model 'no_such_robot'") != std::string::npos);
  }
}

// The runtime alone cannot generate: without an installed compiler a model file is refused by name
// (the tests' main installs the loader, as the CLI does; put it back afterwards).
TEST_CASE("a model file without an installed compiler is a clear error", "[registry]") {
  set_model_file_compiler(nullptr);
  const std::string file = std::string(ROBOMILL_SOURCE_DIR) + "/models/double_pendulum.toml";
  std::string message;
  try {
    load_model(file);
  } catch (const UserError& e) {
    message = e.what();
  }
  install_model_file_loader();
  CHECK(message.find("no model generator linked in") != std::string::npos);
  CHECK(message.find(file) != std::string::npos);
}

// A library built for another model interface is refused with the versions and the remedy.
TEST_CASE("a model table of another interface version is refused", "[registry]") {
  robomill_model_desc desc{};
  desc.abi_version = ROBOMILL_ABI_VERSION - 1;
  desc.name = "old_model";
  try {
    make_model(desc);
    FAIL("expected an error");
  } catch (const UserError& e) {
    const std::string m = e.what();
    CHECK(m.find("old_model") != std::string::npos);
    CHECK(m.find("interface version " + std::to_string(ROBOMILL_ABI_VERSION - 1)) != std::string::npos);
    CHECK(m.find("robomill compile") != std::string::npos);
  }
}

// A real shared library whose table says another interface version (the shipped pendulum's
// generated code compiled against a model_abi.h with the version changed, as a library built by an
// older or newer robomill would be): dlopen succeeds, the table is refused before any other field
// is read, and the message names the library, both versions and the remedy.
TEST_CASE("a model library built for another interface version is refused", "[registry][abi]") {
  namespace fs = std::filesystem;
  const fs::path dir = test::scratch_dir("abi_mismatch");
  const std::string header = test::read_text(fs::path(ROBOMILL_SOURCE_DIR) / "runtime/include/robomill/model_abi.h");
  const std::string line = "#define ROBOMILL_ABI_VERSION " + std::to_string(ROBOMILL_ABI_VERSION);
  REQUIRE(header.find(line) != std::string::npos);
  // generated/pendulum.cpp compiled against the header with `version` in place of ours
  auto build = [&](int version) {
    const fs::path where = dir / ("v" + std::to_string(version));
    fs::create_directories(where / "include" / "robomill");
    std::string changed = header;
    changed.replace(changed.find(line), line.size(), "#define ROBOMILL_ABI_VERSION " + std::to_string(version));
    std::ofstream(where / "include" / "robomill" / "model_abi.h") << changed;
    const fs::path library = where / "pendulum.so";
    const std::string command = std::string(ROBOMILL_TEST_CXX) + " -std=c++17 -O0 -fPIC -shared -DROBOMILL_LOADABLE_MODEL -I" +
                                (where / "include").string() + " " + ROBOMILL_SOURCE_DIR + "/generated/pendulum.cpp -o " +
                                library.string();
    REQUIRE(std::system(command.c_str()) == 0);
    return library.string();
  };
  for (int version : {ROBOMILL_ABI_VERSION - 1, ROBOMILL_ABI_VERSION + 1}) {
    const std::string library = build(version);
    std::string message;
    try {
      load_model_library(library);
    } catch (const UserError& e) {
      message = e.what();
    }
    INFO(message);
    CHECK(message.find(library + ": ") == 0);
    CHECK(message.find("interface version " + std::to_string(version) + ", this robomill has " +
                       std::to_string(ROBOMILL_ABI_VERSION)) != std::string::npos);
    CHECK(message.find("robomill compile") != std::string::npos);
  }
  // The same code against the unchanged header loads, so the refusal above is the version's alone.
  CHECK(load_model_library(build(ROBOMILL_ABI_VERSION)).name == "pendulum");
  fs::remove_all(dir);
}
