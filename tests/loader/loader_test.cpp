// A model file outside models/ reaches the runtime through `robomill compile`: generated,
// compiled by the system compiler into a shared library cached by hash, and loaded.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <fstream>
#include <unistd.h>

#include "core/error.hpp"
#include "core/model.hpp"
#include "core/registry.hpp"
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
  // The key names the generator that wrote the library (the hash of its sources), not only the model.
  REQUIRE(std::regex_search(first.library, std::regex("-gen[0-9a-f]{8}")));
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


namespace {
// A TOML basic string holding any bytes (control characters as \uXXXX).
std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}
}  // namespace

// Reference: a marker file that only the injected code or shell would create. Every free-text
// field a model file writes into the generated code (the description into a comment, frame and
// body names into string literals, the file's name into comments and literals) and the cache path
// that reaches the compiler's command line carry newlines, "*/", quotes, backslashes, $(...),
// backticks and control characters: nothing runs, the code compiles and the names read back.
TEST_CASE("no text of a model file or a path reaches the generated code or a shell unescaped", "[loader][injection]") {
  const fs::path dir = robomill::test::scratch_dir("injection");
  const fs::path marker = dir / "marker";
  const std::string touch = "touch " + marker.string();
  const std::string payload = "ok\n#include <cstdlib>\n__attribute__((constructor)) static void f() { std::system(\"" + touch +
                              "\"); }\n//";
  const std::string nasty = "a\"b\\c*/d$(" + touch + ")e`" + touch + "`f\x01g\x1b[0m\th\r\n" +
                            "#include <cstdlib>\n__attribute__((constructor)) static void g() { std::system(\"" + touch +
                            "\"); }\n/*\\";
  const std::string frame = "tip " + nasty;
  const std::string body = "bob " + nasty;
  const std::string text = "name = \"injection\"\ndescription = " + toml_string(payload + " */ " + nasty) +
                           "\ngravity = [0, \"-g\", 0]\ninputs = [\"torque\"]\noutputs = [" + toml_string(frame) +
                           "]\n[parameters]\nL = 1.0\nm = 1.0\ng = 9.81\n[[coordinates]]\nname = \"theta\"\ninitial = 0.5\n"
                           "[[frames]]\nname = " + toml_string(frame) + "\ntransform = \"rotz(theta) * disp(0, -L, 0)\"\n"
                           "[[bodies]]\nname = " + toml_string(body) + "\nframe = " + toml_string(frame) + "\nmass = \"m\"\n"
                           "[[efforts]]\ntype = \"generalized_force\"\ncoordinate = \"theta\"\nvalue = \"torque\"\n";
  // the file's own name and the cache directory: quotes, $(...), backticks, a backslash, a newline
  // (a name holds no '/': these touch a marker relative to the working directory, the scratch one)
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);
  const fs::path file = dir / "model \"q\" $(touch marker) `touch marker` \\ \n.toml";
  { std::ofstream(file, std::ios::binary) << text; }
  const fs::path cache = dir / "cache $(touch marker) `touch marker` \"x\" 'y' \\";
  ::setenv("ROBOMILL_CACHE", cache.c_str(), 1);
  const CompiledModel compiled = compile_model_file(file.string());
  Model model = load_model_library(compiled.library);
  ::unsetenv("ROBOMILL_CACHE");
  CHECK_FALSE(fs::exists(marker));
  REQUIRE(model.output_names.size() == 1);
  CHECK(model.output_names[0] == frame);  // the literal holds the name byte for byte
  // the check descriptions carry the body's name and the file's name: they still work
  set_parameter(model, "m", -1, "--set m");
  std::string refusal;
  try {
    check_parameter_values(model);
  } catch (const UserError& e) {
    refusal = e.what();
  }
  CHECK(refusal.find("body '" + body + "' mass") != std::string::npos);
  // and the pendulum it describes is the pendulum: M = m L^2
  set_parameter(model, "m", 2.0, "--set m");
  Data d(model);
  compute_dynamics(model, d, 0, model.initial_q, model.initial_qd, Eigen::VectorXd::Zero(1));
  CHECK(d.mass_matrix(0, 0) == Approx(2.0));
  CHECK_FALSE(fs::exists(marker));
  fs::current_path(cwd);
  fs::remove_all(dir);
}
