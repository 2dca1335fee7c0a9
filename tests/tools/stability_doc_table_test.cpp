// tools/stability_doc_table.py: docs/stability.md's table from the comparison.csv files of
// tools/lobes_vs_time_domain.py, and its check of a document against them.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "test_support.hpp"

namespace fs = std::filesystem;

TEST_CASE("the stability doc's table is written from the comparison files and a differing row fails the check",
          "[tools][stability_doc]") {
  // Reference: hand arithmetic. At 4000 rpm the lobe is 1 mm and the time domain is stable at
  // 0.975 mm and chatters from 1.0 mm: the middle, 0.9875 mm, is -1.25 % of the lobe; at 120
  // steps 1.0-1.025 mm is +1.25 %; at 5000 rpm every run at 30 steps chatters ("below", no
  // difference). With 2.0 mm written in place of 1.0 mm the check fails and names the line.
  const fs::path dir = robomill::test::scratch_dir("stability_doc_table");
  for (const char* steps : {"steps_30", "steps_120"}) fs::create_directories(dir / steps);
  const char* head = "spindle_speed_rpm,lobe_m,bifurcation,stable_m,chatter_m,difference\n";
  std::ofstream(dir / "steps_30" / "comparison.csv") << head << "4000,0.001,flip,0.000975,0.001,-0.0125\n"
                                                     << "5000,0.002,flip,,0.0017,\n";
  std::ofstream(dir / "steps_120" / "comparison.csv") << head << "4000,0.001,flip,0.001,0.001025,0.0125\n"
                                                      << "5000,0.002,flip,0.00195,0.002,-0.0125\n";
  const std::string tool = std::string("'") + ROBOMILL_PYTHON + "' '" + ROBOMILL_SOURCE_DIR + "/tools/stability_doc_table.py' '" +
                           dir.string() + "'";
  const auto printed = robomill::test::run_command(tool);
  INFO(printed.output);
  REQUIRE(printed.exit_code == 0);
  CHECK(printed.output.find("| 4000 | 1.000 | 0.975–1.000 | −1.25 % | 1.000–1.025 | +1.25 % |") != std::string::npos);
  CHECK(printed.output.find("| 5000 | 2.000 | below 1.700 | — | 1.950–2.000 | −1.25 % |") != std::string::npos);
  const std::string doc = "# A page\n\nSome text.\n\n" + printed.output + "\n(after the table)\n";
  std::ofstream(dir / "doc.md") << doc;
  const auto same = robomill::test::run_command(tool + " --check '" + (dir / "doc.md").string() + "'");
  INFO(same.output);
  CHECK(same.exit_code == 0);
  std::string tampered = doc;
  tampered.replace(tampered.find("| 4000 | 1.000 |"), 16, "| 4000 | 2.000 |");
  std::ofstream(dir / "doc.md") << tampered;
  const auto differs = robomill::test::run_command(tool + " --check '" + (dir / "doc.md").string() + "'");
  INFO(differs.output);
  CHECK(differs.exit_code == 1);
  CHECK(differs.output.find("doc.md:7: the table differs from the main job's runs") != std::string::npos);
  // the README's form: one column per speed
  const auto columns = robomill::test::run_command(tool + " --transposed");
  INFO(columns.output);
  CHECK(columns.exit_code == 0);
  CHECK(columns.output.find("| time domain, 30 steps/rev (the chart's) | −1.25 % | below 1.700 |") != std::string::npos);
  CHECK(columns.output.find("| time domain, 120 steps/rev | +1.25 % | −1.25 % |") != std::string::npos);
  fs::remove_all(dir);
}
