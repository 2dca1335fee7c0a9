// Dexel stock benchmarks (Release build): the cost of one stock update (one integrator step's
// move of the tool) on the 60 x 40 x 20 mm block of the pocket case at 0.1 mm resolution, for a
// 10 mm end mill slotting 1 mm deep at 0.05 mm per tooth, 3 teeth, 40 steps per revolution (a
// 3.75 um move per step), vertical and with a 10 deg lead, flat and ball. Target: 20 us a step.
#include <benchmark/benchmark.h>

#include <cmath>

#include "stock/dexel.hpp"

using namespace robomill::stock;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {
void slot_steps(benchmark::State& state, EndShape shape, double lead_deg) {
  const std::vector<Vector2d> box = {Vector2d(0, -0.04), Vector2d(0.06, -0.04), Vector2d(0.06, 0), Vector2d(0, 0)};
  DexelStock stock(box, -0.02, 0, 1e-4);
  const EndMill tool = make_end_mill(shape, 0.005, 0, 0.03);
  const double lead = lead_deg * M_PI / 180;
  const Vector3d axis(-std::sin(lead), 0, std::cos(lead));  // leaning back from the feed (+x)
  const double step = 0.05e-3 * 3 / 40;
  ToolPose pose{Vector3d(-0.006, -0.02, -0.001), axis};
  stock.remove(tool, pose);
  long steps = 0;
  for (auto _ : state) {
    ToolPose next = pose;
    next.tip.x() += step;
    if (next.tip.x() > 0.066) next.tip.x() = -0.006, next.tip.y() -= 0.0001;  // a new pass, rarely reached
    stock.remove_move(tool, pose, next);
    pose = next;
    ++steps;
  }
  state.counters["removed_mm3"] = stock.removed_volume() * 1e9;
  state.counters["tip_x_mm"] = pose.tip.x() * 1e3;
}
}  // namespace

static void BM_DexelSlotFlat(benchmark::State& state) { slot_steps(state, EndShape::flat, 0); }
static void BM_DexelSlotFlatLead10(benchmark::State& state) { slot_steps(state, EndShape::flat, 10); }
static void BM_DexelSlotBall(benchmark::State& state) { slot_steps(state, EndShape::ball, 0); }
// Iterations fixed: 8000 steps (30 mm of slot, half of them in the material from x = 0).
BENCHMARK(BM_DexelSlotFlat)->Unit(benchmark::kMicrosecond)->Iterations(8000);
BENCHMARK(BM_DexelSlotFlatLead10)->Unit(benchmark::kMicrosecond)->Iterations(8000);
BENCHMARK(BM_DexelSlotBall)->Unit(benchmark::kMicrosecond)->Iterations(8000);

BENCHMARK_MAIN();
