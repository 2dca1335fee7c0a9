// tools/lobes_vs_time_domain.py (run by the main job): the lobes of robomill stability against
// robomill sweep's time-domain verdicts on the paper's rigid spring robot.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "test_support.hpp"

namespace fs = std::filesystem;

TEST_CASE("the lobes-against-time-domain table brackets the sweep's verdicts around the lobe", "[tools][stability]") {
  // Reference: the full nonlinear model's runs (robomill sweep's chatter verdicts, 30 steps per
  // revolution) at 6000 rpm: every run at or beyond the table's chatter depth chatters, the run at
  // its stable depth does not, and that boundary lies within 10 % of the lobe (2.154 mm).
  const fs::path dir = robomill::test::scratch_dir("lobes_vs_time_domain");
  const std::string cli = std::string("'") + ROBOMILL_CLI + "'";
  const std::string case_file = std::string("'") + ROBOMILL_SOURCE_DIR + "/cases/paper/milling_spring_rigid.toml'";
  auto r = robomill::test::run_command(cli + " stability " + case_file + " --speeds 6000:7500:2 --depth-max 4e-3 --quiet --out '" +
                                       (dir / "lobes").string() + "'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  r = robomill::test::run_command(std::string("'") + ROBOMILL_PYTHON + "' '" + ROBOMILL_SOURCE_DIR +
                                  "/tools/lobes_vs_time_domain.py' " + cli + " " + case_file + " '" +
                                  (dir / "lobes" / "lobes.csv").string() + "' '" + dir.string() + "' 6000");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const robomill::test::CsvTable table = robomill::test::read_csv(dir / "comparison.csv");
  REQUIRE(table.rows.size() == 1);
  const double lobe = table.number(0, "lobe_m"), stable = table.number(0, "stable_m"), chatter = table.number(0, "chatter_m");
  CHECK(lobe == Approx(2.154e-3).epsilon(1e-3));
  CHECK(table.text(0, "bifurcation") == "flip");
  CHECK(stable < chatter);
  CHECK(std::abs(0.5 * (stable + chatter) / lobe - 1) < 0.10);
  CHECK(table.number(0, "difference") == Approx(0.5 * (stable + chatter) / lobe - 1).margin(1e-4));
  const robomill::test::CsvTable runs = robomill::test::read_csv(dir / "6000" / "sweep.csv");
  REQUIRE(runs.rows.size() == 13);
  int checked = 0;
  for (size_t k = 0; k < runs.rows.size(); ++k) {
    const double depth = runs.number(k, "milling.axial_depth");
    if (depth >= chatter * (1 - 1e-5)) {
      CHECK(runs.number(k, "chatter") == 1);
      ++checked;
    }
    if (std::abs(depth / stable - 1) < 1e-5) {
      CHECK(runs.number(k, "chatter") == 0);
      ++checked;
    }
  }
  CHECK(checked >= 2);
  fs::remove_all(dir);
}
