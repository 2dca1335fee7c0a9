// Dexel stock benchmarks (Release build): the cost of one stock update (one integrator step's
// move of the tool) on the 60 x 40 x 20 mm block of the pocket case at 0.1 mm resolution, for a
// 10 mm end mill slotting 1 mm deep at 0.05 mm per tooth, 3 teeth, 40 steps per revolution (a
// 3.75 um move per step), vertical and with a 10 deg lead, flat and ball, by the tool's whole
// solid (DexelStock::remove_move) and by the teeth's wedges plus a force (what a run does per
// accepted step). Target: 20 us a step.
#include <benchmark/benchmark.h>

#include <cmath>

#include "stock/dexel.hpp"
#include "stock/dexel_cut.hpp"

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

// What a run's accepted step costs the stock (stock/dexel_cut.hpp): the three teeth's wedges of
// one step (9 deg of spindle, in 2 deg sub-steps) and one force evaluation, the same slot, 30 deg
// helix.
static void BM_DexelTeethSlotStep(benchmark::State& state) {
  const std::vector<Vector2d> box = {Vector2d(0, -0.04), Vector2d(0.06, -0.04), Vector2d(0.06, 0), Vector2d(0, 0)};
  DexelStock stock(box, -0.02, 0, 1e-4);
  robomill::milling::ToolGeometry g;
  g.diameter = 0.01, g.teeth = 3, g.helix_angle = M_PI / 6;
  const DexelCutter cutter = make_dexel_cutter(make_end_mill(EndShape::flat, 0.005, 0, 0.03), g);
  robomill::milling::CuttingLaw law;
  law.Ktc = 796e6, law.Krc = 168.8e6, law.Kac = 222e6, law.Kte = 27.7e3, law.Kre = 30.8e3, law.Kae = 1.8e3;
  DexelChips chips;
  const double step = 0.05e-3 * 3 / 40, dtheta = 2 * M_PI / 40;
  Vector3d tip(-0.0051, -0.02, -0.001);
  double theta = 0, fx = 0;
  for (auto _ : state) {
    const Vector3d next = tip + Vector3d(step, 0, 0);
    fx += dexel_cutting_force(stock, cutter, law, theta + dtheta, next, chips).x();
    remove_swept_by_teeth(stock, cutter, theta, tip, theta + dtheta, next);
    tip = next, theta += dtheta;
  }
  benchmark::DoNotOptimize(fx);
  state.counters["removed_mm3"] = stock.removed_volume() * 1e9;
  state.counters["tip_x_mm"] = tip.x() * 1e3;
}
BENCHMARK(BM_DexelTeethSlotStep)->Unit(benchmark::kMicrosecond)->Iterations(8000);

// The same slot cut in its steady state: the slot cut by the whole solid to x = 0.5 mm (the tool
// whole in the material), then 25 revolutions (1000 steps) of the teeth. `force`: one force per
// step as a run's accepted step (else the state-memory update alone: the teeth's wedges). Shapes
// and axes: the flat end mill along z (the row-aligned sweep and flank force), and the general
// edge model with a ball end along z and a flat end mill at a 10 deg lead (tilted: the
// helicoids' clips on every line), as the robot loop's ramps, helices and tilts take it.
static void teeth_steady(benchmark::State& state, EndShape shape, double lead_deg, bool force, bool general_force = false) {
  const std::vector<Vector2d> box = {Vector2d(0, -0.04), Vector2d(0.06, -0.04), Vector2d(0.06, 0), Vector2d(0, 0)};
  DexelStock stock(box, -0.02, 0, 1e-4);
  robomill::milling::ToolGeometry g;
  g.diameter = 0.01, g.teeth = 3, g.helix_angle = M_PI / 6;
  const DexelCutter cutter = make_dexel_cutter(make_end_mill(shape, 0.005, 0, 0.03), g);
  robomill::milling::CuttingLaw law;
  law.Ktc = 796e6, law.Krc = 168.8e6, law.Kac = 222e6, law.Kte = 27.7e3, law.Kre = 30.8e3, law.Kae = 1.8e3;
  DexelChips chips;
  const double lead = lead_deg * M_PI / 180, step = 0.05e-3 * 3 / 40, dtheta = 2 * M_PI / 40;
  ToolPose pose{Vector3d(-0.006, -0.02, -0.001), Vector3d(-std::sin(lead), 0, std::cos(lead))};
  ToolPose start = pose;
  start.tip.x() = 0.0005;
  stock.remove_move(cutter.shape, pose, start);
  pose = start;
  double theta = 0, fx = 0;
  for (auto _ : state) {
    ToolPose next = pose;
    next.tip.x() += step;
    // the vertical flat end mill: the row-aligned flank force, as the robot loop takes it
    if (force)
      fx += (lead_deg == 0 && shape == EndShape::flat && !general_force ? dexel_cutting_force(stock, cutter, law, theta + dtheta, next.tip, chips)
                                                     : dexel_cutting_force(stock, cutter, law, theta + dtheta, next, chips))
                .x();
    remove_swept_by_teeth(stock, cutter, theta, pose, theta + dtheta, next);
    pose = next, theta += dtheta;
  }
  benchmark::DoNotOptimize(fx);
  state.counters["removed_mm3"] = stock.removed_volume() * 1e9;
}
static void BM_DexelTeethSteadyFlatSweep(benchmark::State& s) { teeth_steady(s, EndShape::flat, 0, false); }
static void BM_DexelTeethSteadyFlatStep(benchmark::State& s) { teeth_steady(s, EndShape::flat, 0, true); }
// the vertical flat end mill's row-aligned sweep with the general model's force (end teeth included)
static void BM_DexelTeethSteadyFlatGeneralForceStep(benchmark::State& s) { teeth_steady(s, EndShape::flat, 0, true, true); }
static void BM_DexelGeneralBallSweep(benchmark::State& s) { teeth_steady(s, EndShape::ball, 0, false); }
static void BM_DexelGeneralBallStep(benchmark::State& s) { teeth_steady(s, EndShape::ball, 0, true); }
static void BM_DexelGeneralFlatLead10Sweep(benchmark::State& s) { teeth_steady(s, EndShape::flat, 10, false); }
static void BM_DexelGeneralFlatLead10Step(benchmark::State& s) { teeth_steady(s, EndShape::flat, 10, true); }
BENCHMARK(BM_DexelTeethSteadyFlatSweep)->Unit(benchmark::kMicrosecond)->Iterations(1000);
BENCHMARK(BM_DexelTeethSteadyFlatStep)->Unit(benchmark::kMicrosecond)->Iterations(1000);
BENCHMARK(BM_DexelTeethSteadyFlatGeneralForceStep)->Unit(benchmark::kMicrosecond)->Iterations(1000);
BENCHMARK(BM_DexelGeneralBallSweep)->Unit(benchmark::kMicrosecond)->Iterations(1000);
BENCHMARK(BM_DexelGeneralBallStep)->Unit(benchmark::kMicrosecond)->Iterations(1000);
BENCHMARK(BM_DexelGeneralFlatLead10Sweep)->Unit(benchmark::kMicrosecond)->Iterations(1000);
BENCHMARK(BM_DexelGeneralFlatLead10Step)->Unit(benchmark::kMicrosecond)->Iterations(1000);

BENCHMARK_MAIN();
