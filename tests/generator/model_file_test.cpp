// Every mistake in a model file gives FILE:LINE: what is wrong, exit code 2, and nothing written.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {
const char* const good_header = R"(name = "bad"
gravity = [0, "-g", 0]
[parameters]
L = 1.0
g = 9.81
m = 2.0
[[coordinates]]
name = "q0"
)";

struct Outcome {
  int exit_code;
  std::string message;
  bool wrote_something;
};

Outcome generate(const std::string& text) {
  static int counter = 0;
  const fs::path dir = fs::temp_directory_path() / ("robomill_model_file_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  fs::create_directories(dir / "out");
  const fs::path file = dir / "bad.toml";
  std::ofstream(file) << text;
  const auto r = robomill::test::run_command(std::string(ROBOMILL_GEN) + " " + file.string() + " --out " + (dir / "out").string());
  Outcome o{r.exit_code, r.output, !fs::is_empty(dir / "out")};
  fs::remove_all(dir);
  return o;
}

void expect_error(const std::string& text, int line, const std::string& fragment) {
  const Outcome o = generate(text);
  INFO(o.message);
  REQUIRE(o.exit_code == 2);
  REQUIRE(o.message.find("bad.toml:" + std::to_string(line) + ": ") != std::string::npos);
  REQUIRE(o.message.find(fragment) != std::string::npos);
  REQUIRE_FALSE(o.wrote_something);
}
}  // namespace

TEST_CASE("a correct model file generates (the control case for the tests below)", "[model_file]") {
  const Outcome o = generate(std::string(good_header) +
                             "[[frames]]\nname = \"arm\"\ntransform = \"rotz(q0) * disp(L, 0, 0)\"\n"
                             "[[bodies]]\nname = \"b\"\nframe = \"arm\"\nmass = \"m\"\n");
  INFO(o.message);
  REQUIRE(o.exit_code == 0);
  REQUIRE(o.wrote_something);
}

TEST_CASE("model file mistakes are reported with file and line", "[model_file]") {
  const std::string frame = "[[frames]]\nname = \"arm\"\ntransform = \"rotz(q0) * disp(L, 0, 0)\"\n";
  const std::string body = "[[bodies]]\nname = \"b\"\nframe = \"arm\"\nmass = \"m\"\n";
  SECTION("TOML syntax") { expect_error(std::string(good_header) + "[[frames]\n", 9, "bad.toml:9"); }
  SECTION("unknown symbol in an expression") {
    expect_error(std::string(good_header) + "[[frames]]\nname = \"arm\"\ntransform = \"rotz(q0) * disp(Lx, 0, 0)\"\n" + body, 11, "Lx");
  }
  SECTION("undefined parent frame") {
    expect_error(std::string(good_header) + "[[frames]]\nname = \"arm\"\nparent = \"nowhere\"\ntransform = \"rotz(q0)\"\n" + body, 9, "'nowhere', which is not defined");
  }
  SECTION("cyclic parent frames") {
    expect_error(std::string(good_header) +
                     "[[frames]]\nname = \"a\"\nparent = \"b\"\ntransform = \"rotz(q0)\"\n"
                     "[[frames]]\nname = \"b\"\nparent = \"a\"\ntransform = \"disp(L, 0, 0)\"\n",
                 9, "cycle");
  }
  SECTION("a body on no frame") {
    expect_error(std::string(good_header) + frame + "[[bodies]]\nname = \"b\"\nmass = \"m\"\n", 12, "is on no frame");
  }
  SECTION("a body on an undefined frame") {
    expect_error(std::string(good_header) + frame + "[[bodies]]\nname = \"b\"\nframe = \"hand\"\nmass = \"m\"\n", 12, "'hand', which is not defined");
  }
  SECTION("negative mass") {
    expect_error(std::string(good_header) + frame + "[[bodies]]\nname = \"b\"\nframe = \"arm\"\nmass = \"-m\"\n", 15,
                 "body 'b' mass = -2 must not be negative (from m = 2");
  }
  SECTION("inertia not positive definite") {
    expect_error(std::string(good_header) + frame + body + "inertia = [1, 1, -1]\n", 16, "has a negative principal moment -1");
  }
  SECTION("inertia against the triangle inequality") {
    expect_error(std::string(good_header) + frame + body + "inertia = [1, 1, 3]\n", 16,
                 "violates the triangle inequality: principal moment 3 > 1 + 1");
  }
  SECTION("a mass-0 point body: M singular") {
    expect_error(std::string(good_header) + frame + "[[bodies]]\nname = \"b\"\nframe = \"arm\"\nmass = 0\n", 7,
                 "the mass matrix is singular at the initial state: coordinate 'q0' moves no mass or inertia");
  }
  SECTION("transform with the wrong number of arguments") {
    expect_error(std::string(good_header) + "[[frames]]\nname = \"arm\"\ntransform = \"rotz(q0) * disp(L, 0)\"\n" + body, 11, "'disp' takes 3 arguments, got 2");
  }
  SECTION("unknown transform") {
    expect_error(std::string(good_header) + "[[frames]]\nname = \"arm\"\ntransform = \"rot(q0)\"\n" + body, 11, "unknown transform 'rot'");
  }
  SECTION("a coordinate that nothing uses") {
    expect_error(std::string(good_header) + "[[coordinates]]\nname = \"q1\"\n" + frame + body, 9, "'q1' is used by no frame transform or effort");
  }
  SECTION("a misspelt key") {
    expect_error(std::string(good_header) + frame + "[[bodies]]\nname = \"b\"\nframe = \"arm\"\nmas = \"m\"\n", 15, "unknown key 'mas'");
  }
  SECTION("a name defined twice") {
    expect_error(std::string(good_header) + "[[coordinates]]\nname = \"L\"\n" + frame + body, 9, "'L' is defined twice (lines 4 and 9)");
  }
}
