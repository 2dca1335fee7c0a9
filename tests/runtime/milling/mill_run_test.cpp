#include "milling/mill_run.hpp"

#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "test_support.hpp"

using namespace robomill::milling;
namespace fs = std::filesystem;

namespace {
const std::string slot = std::string(ROBOMILL_SOURCE_DIR) + "/cases/benchmark/sdm_1dof_slot.toml";
}

TEST_CASE("a milling run asked to stop keeps its rows and says it was interrupted", "[milling][mill]") {
  // Reference: the whole run's own rows. The stopped run's rows are the first rows of the whole run.
  const fs::path dir = robomill::test::scratch_dir("mill_run");
  const MillRunStatus whole = mill_case_file(slot, (dir / "whole").string(), false, nullptr);
  REQUIRE(whole.status == "complete");
  const std::atomic<bool> stop{true};
  const MillRunStatus stopped = mill_case_file(slot, (dir / "stopped").string(), false, &stop);
  CHECK(stopped.status == "interrupted");
  const auto summary = nlohmann::json::parse(robomill::test::read_text(dir / "stopped" / "summary.json"));
  CHECK(summary["status"] == "interrupted");
  const auto a = robomill::test::read_csv(dir / "whole" / "timeseries.csv");
  const auto b = robomill::test::read_csv(dir / "stopped" / "timeseries.csv");
  REQUIRE(b.rows.size() >= 1);
  REQUIRE(b.rows.size() < a.rows.size());
  for (size_t i = 0; i < b.rows.size(); ++i) CHECK(b.rows[i] == a.rows[i]);
}

TEST_CASE("a milling case refused before its first row leaves no run directory", "[milling][mill]") {
  const fs::path dir = robomill::test::scratch_dir("mill_run_refused");
  const fs::path bad = dir / "bad.toml";
  std::string text = robomill::test::read_text(slot);
  const auto at = text.find("axial_depth = 3e-4");
  REQUIRE(at != std::string::npos);
  text.replace(at, 18, "axial_depth = -1e-3");
  std::ofstream(bad) << text;
  try {
    mill_case_file(bad.string(), (dir / "out").string(), false, nullptr);
    FAIL("accepted a negative depth");
  } catch (const robomill::UserError& e) {
    CHECK(e.exit_code == 2);
    CHECK(std::string(e.what()).find(bad.string() + ":") == 0);
  }
  CHECK_FALSE(fs::exists(dir / "out"));
}
