// `robomill lobes` / `robomill mill`: the time-domain lobes bound each of their simulations as a
// `mill` run of the cut is, before anything is written.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "test_support.hpp"

namespace fs = std::filesystem;

TEST_CASE("time-domain lobes refuse a simulation of more than 1e9 steps before writing anything", "[milling][cli]") {
  // Reference: the step count by hand. At the slowest speed, 5000 rpm, a tooth period of the
  // 2-tooth tool is 6 ms; 32 steps per period of the 922 Hz mode make ceil(6e-3 * 922 * 32) = 178
  // steps per tooth period, times 1e7 tooth periods: 1.78e9 steps.
  const fs::path dir = robomill::test::scratch_dir("lobes_bounds");
  std::string text = robomill::test::read_text(std::string(ROBOMILL_SOURCE_DIR) + "/cases/benchmark/sdm_1dof_slot.toml");
  text.replace(text.find("tooth_periods = 80"), 18, "tooth_periods = 10000000");
  std::ofstream(dir / "case.toml") << text;
  const std::string lobes = std::string(ROBOMILL_CLI) + " lobes " + (dir / "case.toml").string() +
                            " --method time-domain --quiet --out " + (dir / "out").string();
  const auto r = robomill::test::run_command(lobes + " --speeds 5000:25000:3 --depth-max 1e-3");
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("case.toml:22: the run is 1.78e+09 integration steps") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "out"));
  const auto deep = robomill::test::run_command(lobes + " --speeds 5000:25000:3 --depth-max 2");
  CHECK(deep.exit_code == 2);
  CHECK(deep.output.find("--depth-max must be at most 1 m") != std::string::npos);
  fs::remove_all(dir);
}
