#include "milling/case_lobes.hpp"

#include <catch2/catch.hpp>
#include <string>

#include "core/error.hpp"

using namespace robomill;
using namespace robomill::milling;

namespace {
const std::string slot = std::string(ROBOMILL_SOURCE_DIR) + "/cases/benchmark/sdm_1dof_slot.toml";
}

TEST_CASE("lobes stopped between blocks keep the speeds done, each as a whole run has it", "[milling][lobes]") {
  // Reference: a second run of all the speeds. Every speed is an independent eigenvalue problem,
  // so the block a speed falls in cannot change its numbers.
  std::vector<double> rpm;
  for (int i = 0; i < 12; ++i) rpm.push_back(9000 + 200.0 * i);
  const LobesPlan plan = plan_lobes(slot, rpm, 1e-3, "sdm");
  const CaseLobes whole = run_lobes(plan);
  REQUIRE_FALSE(whole.interrupted);
  REQUIRE(whole.critical_depth.size() == rpm.size());
  int blocks = 0;
  const CaseLobes part = run_lobes(plan, {}, [&] { return blocks++ == 1; });  // stop before the second block
  REQUIRE(part.interrupted);
  REQUIRE(part.spindle_speed_rpm.size() == 4);  // a block is 2 x the 2 threads
  for (size_t i = 0; i < part.spindle_speed_rpm.size(); ++i) {
    CHECK(part.spindle_speed_rpm[i] == rpm[i]);
    CHECK(part.critical_depth[i] == whole.critical_depth[i]);
    CHECK(part.bifurcation[i] == whole.bifurcation[i]);
  }
  CHECK(part.spectral_radius.rows() == 4);
  CHECK(part.spectral_radius == whole.spectral_radius.topRows(4));
}

TEST_CASE("lobes refuse a bad method, depth or speed, named as the caller names them", "[milling][lobes]") {
  const LobesArgumentNames flags{"--speeds", "--depth-max", "--method"};
  auto message = [&](const std::vector<double>& rpm, double depth, const std::string& method) {
    try {
      plan_lobes(slot, rpm, depth, method, flags);
    } catch (const UserError& e) {
      CHECK(e.exit_code == 2);
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  CHECK(message({1e4}, 1e-3, "dde") == "--method must be time-domain, sdm, fdm or zoa, got 'dde'");
  CHECK(message({1e4}, 0, "sdm") == "--depth-max must be positive (m)");
  CHECK(message({1e4}, 2, "time-domain") == "--depth-max must be at most 1 m");
  CHECK(message({}, 1e-3, "sdm") == "--speeds: give at least one spindle speed");
  CHECK(message({1e4, 2e6}, 1e-3, "zoa").find("--speeds: 2000000") == 0);
  CHECK(message(std::vector<double>(100001, 1e4), 1e-3, "zoa") == "--speeds: 100001 spindle speeds, at most 100000");
  CHECK(message({1e4}, 1e-3, "zoa") == "accepted");
}
