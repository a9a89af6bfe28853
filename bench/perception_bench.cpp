// The ball filter's latency (engine/perception/ball_filter.hpp, Google Benchmark): time per frame
// update (prediction over the 5 ms frame period plus the update), for the unscented and the
// extended prediction, over a whole incoming flight of frames through its bounce; and one
// estimate_at (the prediction the planner asks for). Frames from a fixed, seeded drive.
#include <vector>

#include <benchmark/benchmark.h>

#include "engine/perception/ball_filter.hpp"
#include "engine/world/camera.hpp"

namespace {

using namespace pingpong;

std::vector<world::Frame> drive_frames() {
  physics::BallState ball;
  ball.position = physics::Vec3(0.1, 1.7, 0.3);
  ball.velocity = physics::Vec3(-0.3, -6.0, 1.4);
  ball.spin = physics::Vec3(30.0, 0.0, 10.0);  // bounces on the robot's half at 0.39 s
  Rng rng(1);
  return world::take_frames(world::WorldCoefficients{}, ball, physics::TableParams{}, 0.5, {}, rng);
}

void BM_FilterFlight(benchmark::State& state) {
  const auto frames = drive_frames();
  perception::FilterParams params;
  params.kind =
      state.range(0) == 0 ? perception::FilterKind::kUnscented : perception::FilterKind::kExtended;
  for (auto _ : state) {
    perception::BallFilter filter(params);
    for (const auto& f : frames) filter.add_frame(f);
    benchmark::DoNotOptimize(filter.estimate());
  }
  // Per frame: the whole flight's time over its frames.
  state.counters["frames"] = static_cast<double>(frames.size());
  state.counters["per_frame"] = benchmark::Counter(
      static_cast<double>(frames.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetLabel(state.range(0) == 0 ? "unscented" : "extended");
}
BENCHMARK(BM_FilterFlight)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_EstimateAt(benchmark::State& state) {
  const auto frames = drive_frames();
  perception::BallFilter filter;
  for (std::size_t k = 0; k < 60; ++k) filter.add_frame(frames[k]);  // before the bounce
  double ahead = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(filter.estimate_at(filter.time() + 0.010 + ahead));
    ahead = ahead > 0.1 ? 0.0 : ahead + 0.001;
  }
}
BENCHMARK(BM_EstimateAt)->Unit(benchmark::kMicrosecond);

}  // namespace
