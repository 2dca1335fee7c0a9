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
    return test::named_as(e.what(), file.string(), "case.toml");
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
  CHECK(refusal("spindle_speed_rpm = 10100", "spindle_speed_rpm = 0.5") ==
        "case.toml:19: 'spindle_speed_rpm' is less than 1 rpm (a milling spindle turns at 100s to 10000s)");
  CHECK(refusal("tooth_periods = 80", "tooth_periods = 80\nsurface_angle_step = 1e-300")
            .find("case.toml:23: 'surface_angle_step' is less than 1e-6 rad") == 0);
  // Reference: the step count by hand. At 10100 rpm and 2 teeth a tooth period is 2.97 ms; 1e7
  // steps per period of the 922 Hz mode make ceil(2.97e-3 * 922 * 1e7) = 2.74e7 steps per tooth
  // period, times 80 tooth periods: 2.19e9 steps.
  CHECK(refusal("steps_per_mode_period = 32", "steps_per_mode_period = 10000000")
            .find("case.toml:22: the run is 2.19e+09 integration steps") == 0);
  CHECK(refusal("steps_per_mode_period = 32", "steps_per_mode_period = 3000000").empty());  // 6.6e8
  CHECK(refusal("tooth_periods = 80", "tooth_periods = 80\nduration = 1e5")
            .find("case.toml:23: the run is") == 0);  // the duration sets the length
  // a straight cut's workpiece is as long as the cut: 80 tooth periods of 9 mm are 0.72 m, legal;
  // 1e7 of them are 9e4 m, a grid of 7.2e7 x 30 cells of 1.25 mm (the reference: that
  // arithmetic), above 1e8
  CHECK(refusal("feed_per_tooth = 1e-4", "feed_per_tooth = 9e-3").empty());
  CHECK(refusal("feed_per_tooth = 1e-4  # m (time domain only)\naxial_depth = 3e-4     # m (robomill mill)\n"
                "spindle_speed_rpm = 10100\n\n[simulation]\ntooth_periods = 80\nsteps_per_mode_period = 32",
                "feed_per_tooth = 9e-3\naxial_depth = 3e-4\nspindle_speed_rpm = 10100\n\n[simulation]\n"
                "tooth_periods = 10000000\nsteps_per_mode_period = 1")
            .find("case.toml:22: the workpiece's surface grid would be 7.2e+07 x ") == 0);
}

TEST_CASE("[cutting] edge_per: axial_depth by default, edge_length on request, anything else refused",
          "[case_file][milling]") {
  // Reference: the key's documented values (docs/case-file.md); the forces each convention gives
  // are checked against Altintas' closed form in forces_test.cpp.
  const std::string file = std::string(ROBOMILL_SOURCE_DIR) + "/cases/benchmark/sdm_1dof_slot.toml";
  CHECK(read_milling_case(file).law.edge_per == EdgeMeasure::axial_depth);
  auto with = [&](const std::string& line) {
    std::string text = test::read_text(file);
    const size_t at = text.find("\nKtc");
    REQUIRE(at != std::string::npos);
    text.insert(at + 1, line + "\n");
    const fs::path path = test::scratch_dir("milling_case_file") / "case.toml";
    std::ofstream(path) << text;
    return path.string();
  };
  CHECK(read_milling_case(with("edge_per = \"edge_length\"")).law.edge_per == EdgeMeasure::edge_length);
  CHECK(read_milling_case(with("edge_per = \"axial_depth\"")).law.edge_per == EdgeMeasure::axial_depth);
  CHECK(refusal("\nKtc", "\nedge_per = \"helix\"\nKtc").find("case.toml:") == 0);
  CHECK(refusal("\nKtc", "\nedge_per = \"helix\"\nKtc").find("'edge_per' must be \"axial_depth\" or \"edge_length\"") !=
        std::string::npos);
}
