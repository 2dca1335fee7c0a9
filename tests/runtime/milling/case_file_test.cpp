// The milling case reader's bounds on absurd but finite values (FILE:LINE of the value).
#include "milling/case_file.hpp"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "test_support.hpp"

using namespace robomill;
using namespace robomill::milling;
namespace fs = std::filesystem;

namespace {
// The benchmark case with FROM replaced by TO; the error of reading it and making its `mill`
// scenario ("" if both accept it), with the file named "case.toml".
std::string refusal(const std::string& from, const std::string& to) {
  std::string text = test::read_text(std::string(ROBOMILL_SOURCE_DIR) + "/cases/benchmark/sdm_1dof_slot.toml");
  const size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), to);
  const fs::path file = test::scratch_dir("milling_case_file") / "case.toml";
  std::ofstream(file) << text;
  try {
    mill_scenario(read_milling_case(file.string()));
  } catch (const UserError& e) {
    CHECK(e.exit_code == 2);
    const std::string message = e.what();
    const std::string prefix = file.string() + ":";
    return message.rfind(prefix, 0) == 0 ? "case.toml:" + message.substr(prefix.size()) : message;
  }
  return "";
}
}  // namespace

TEST_CASE("absurd milling values are refused at their line before anything runs", "[case_file][milling]") {
  CHECK(refusal("", "").empty());
  // k = m (2 pi f)^2 of a 1e300 Hz mode is infinite
  CHECK(refusal("frequency = 922.0", "frequency = 1e300").find("case.toml:12: mode: its mass, damping or stiffness is "
                                                                "more than 1e15") == 0);
  CHECK(refusal("spindle_speed_rpm = 10100", "spindle_speed_rpm = 2e6") ==
        "case.toml:19: 'spindle_speed_rpm' is more than 1e6 rpm (the fastest spindles turn at a few 1e5 rpm)");
  // Reference: the step count by hand. At 10100 rpm and 2 teeth a tooth period is 2.97 ms; 1e7
  // steps per period of the 922 Hz mode make ceil(2.97e-3 * 922 * 1e7) = 2.74e7 steps per tooth
  // period, times 80 tooth periods: 2.19e9 steps.
  CHECK(refusal("steps_per_mode_period = 32", "steps_per_mode_period = 10000000")
            .find("case.toml:22: the run is 2.19e+09 integration steps") == 0);
  CHECK(refusal("steps_per_mode_period = 32", "steps_per_mode_period = 3000000").empty());  // 6.6e8
  CHECK(refusal("tooth_periods = 80", "tooth_periods = 80\nduration = 1e5")
            .find("case.toml:23: the run is") == 0);  // the duration sets the length
}
