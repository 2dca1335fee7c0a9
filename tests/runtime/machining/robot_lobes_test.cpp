#include "machining/robot_lobes.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "../milling/stability_benchmark.hpp"
#include "core/error.hpp"

using namespace robomill;
using namespace robomill::machining;
using robomill::test::rpm;
using robomill::test::stability_benchmark;

TEST_CASE("the lobe boundary scan finds SDM's bisected critical depth and its kind", "[machining][stability]") {
  // Reference: milling::critical_depth, a bisection on |mu| = 1 over the whole range (a second
  // search of the same multiplier), and its flip flag. Where the cut is stable at low depth and
  // becomes unstable once, the first crossing from 0 is that depth.
  for (const double immersion : {1.0, 0.1}) {
    milling::SdmWorkspace ws(stability_benchmark(immersion, false), {});
    const double depth_max = immersion == 1.0 ? 1e-3 : 5e-3;
    int flips = 0;
    for (int i = 0; i <= 20; ++i) {
      ws.set_speed(rpm(5000 + 1000 * i));
      bool flip = false;
      const double bisected = milling::critical_depth(ws, depth_max, 1e-9 * depth_max, &flip);
      const LobeBoundary b = lobe_boundary(ws, depth_max, 25);
      INFO("a/D " << immersion << ", " << 5000 + 1000 * i << " rpm");
      if (bisected >= depth_max) {
        CHECK(b.kind == "none");
        CHECK(b.depth == depth_max);
        continue;
      }
      CHECK(std::abs(b.depth - bisected) <= 1e-4 * depth_max);
      CHECK(b.kind == (flip ? "flip" : "hopf"));
      flips += flip;
    }
    if (immersion == 0.1) CHECK(flips >= 1);
  }
}

TEST_CASE("robot lobes refuse settings out of range, named as the caller names them", "[machining][stability]") {
  RobotLobesSettings s;
  s.spindle_speed_rpm = {8000};
  s.depth_max = 1e-3;
  auto message = [](const RobotLobesSettings& v) {
    try {
      check_robot_lobes_settings(v, {"--depth-max", "--method", "--along-path", "--intervals", "--depth-steps",
                                     "--at-rpm", "--speeds", "--threads"});
    } catch (const UserError& e) {
      CHECK(e.exit_code == 2);
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  CHECK(message(s) == "accepted");
  auto with = [&](auto edit) {
    RobotLobesSettings v = s;
    edit(v);
    return message(v);
  };
  CHECK(with([](auto& v) { v.depth_max = NAN; }) == "--depth-max must be a positive depth (m)");
  CHECK(with([](auto& v) { v.method = "zoa"; }) == "--method must be sdm or fdm, got 'zoa'");
  CHECK(with([](auto& v) { v.intervals = 1; }) == "--intervals must be between 2 and 10000");
  CHECK(with([](auto& v) { v.threads = 0; }) == "--threads must be between 1 and 1024");
  CHECK(with([](auto& v) { v.spindle_speed_rpm = {8000, -1}; }).find("--speeds: -1") == 0);
}
