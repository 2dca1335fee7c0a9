// The case reader's bounds on absurd but finite values: every refusal names the file and line of
// the value, and the values at the bounds are accepted.
#include "simulate/case_file.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "test_support.hpp"

using namespace robomill;
namespace fs = std::filesystem;

namespace {
// The error read_case_file gives for TEXT ("" if it accepts it).
std::string refusal(const std::string& text) {
  const fs::path file = test::scratch_dir("case_file") / "case.toml";
  std::ofstream(file) << text;
  try {
    read_case_file(file.string());
  } catch (const UserError& e) {
    CHECK(e.exit_code == 2);
    return test::named_as(e.what(), file.string(), "case.toml");
  }
  return "";
}
const std::string pendulum = "model = \"pendulum\"\n";
}  // namespace

// Reference: the bound's arithmetic, duration / step <= 1e9, on steps that are powers of two so
// the ratios are exact (2^29 and 2^30 steps on either side of 1e9).
TEST_CASE("a run of more than 1e9 integration steps is refused at the step's line", "[case_file]") {
  const double step = std::ldexp(1.0, -31);  // 4.66e-10 s
  char text[200];
  std::snprintf(text, sizeof text, "duration = 0.25\n[integrator]\nstep = %.17g\n", step);
  CHECK(refusal(pendulum + text).empty());  // 2^29 = 5.4e8 steps
  std::snprintf(text, sizeof text, "duration = 0.5\n[integrator]\nstep = %.17g\n", step);
  CHECK(refusal(pendulum + text).find("case.toml:4: 'step' = 4.65661e-10 s makes 'duration' / step = 1.07e+09 "
                                      "integration steps, more than 1e+09") == 0);
  CHECK(refusal(pendulum + "[integrator]\nstep = 1e-300\n").find("case.toml:3: 'step' = 1e-300 s makes") == 0);
  // the default step (1 ms) over a long duration: told at the duration
  CHECK(refusal(pendulum + "duration = 2e6\noutput_step = 1.0\n").find("case.toml:2: 'step' = 0.001 s makes") == 0);
  // CVODE chooses its own steps (bounded per output row by max_steps)
  CHECK(refusal(pendulum + "duration = 2e6\noutput_step = 1.0\n[integrator]\nmethod = \"cvode\"\n").empty());
  CHECK(refusal(pendulum + "[integrator]\nstep = 1e300\n") == "case.toml:3: 'step' must not exceed 'duration' (s)");
  CHECK(refusal(pendulum + "[integrator]\nstep = 1.0\n").empty());  // the default duration, 1 s
  // an output step far below the step: bounded as rows
  CHECK(refusal(pendulum + "output_step = 1e-300\n").find("case.toml:2: 'duration' / 'output_step' is more than 1e8") == 0);
}

// Reference: double precision resolves 16 digits, so a relative tolerance below 1e-15 cannot be
// met and one above 1e-2 accepts a Newton iterate or a CVODE step that is wrong in its 2nd digit.
TEST_CASE("tolerances outside what double precision can meet or what means anything are refused", "[case_file]") {
  CHECK(refusal(pendulum + "[integrator]\ntolerance = 1e-15\n").empty());
  CHECK(refusal(pendulum + "[integrator]\ntolerance = 1e-2\n").empty());
  CHECK(refusal(pendulum + "[integrator]\ntolerance = 1e300\n") ==
        "case.toml:3: 'tolerance' must lie in [1e-15, 1e-2] (a relative tolerance)");
  CHECK(refusal(pendulum + "[integrator]\ntolerance = 1e-300\n").find("case.toml:3: 'tolerance' must lie in") == 0);
  CHECK(refusal(pendulum + "[integrator]\nmethod = \"cvode\"\nrelative_tolerance = 0.5\n")
            .find("case.toml:4: 'relative_tolerance' must lie in [1e-15, 1e-2]") == 0);
  CHECK(refusal(pendulum + "[integrator]\nmethod = \"cvode\"\nabsolute_tolerance = 10\n")
            .find("case.toml:4: 'absolute_tolerance' must be at most 1") == 0);
  CHECK(refusal(pendulum + "[integrator]\nmethod = \"cvode\"\nabsolute_tolerance = 1e-14\n").empty());
}

TEST_CASE("initial values and inputs are bounded as parameters are, at their line", "[case_file]") {
  CHECK(refusal(pendulum + "[initial]\ntheta = 1e15\n").empty());
  CHECK(refusal(pendulum + "[initial]\ntheta = 1e300\n") ==
        "case.toml:3: initial value 'theta' is more than 1e15 in magnitude (SI units; E of steel is 2.1e11 Pa): a unit "
        "mistake?");
  CHECK(refusal(pendulum + "[inputs]\ntorque = -1e300\n").find("case.toml:3: input 'torque' is more than 1e15") == 0);
  CHECK(refusal(pendulum + "[inputs]\ntorque = { function = \"sine\", amplitude = 1e300 }\n")
            .find("case.toml:3: input 'torque' 'amplitude' is more than 1e15") == 0);
}
