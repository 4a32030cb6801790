// Simulator throughput: whole EuRoC empty-world missions with the straight-line planner.
// Reports the real-time factor (simulated seconds per wall second) as a counter.
#include <benchmark/benchmark.h>

#include "mavnav/sim/mission.hpp"

namespace {

void BM_Mission(benchmark::State& state, const char* task) {
  const mavnav::sim::Mission mission = mavnav::sim::make_task(task);
  mavnav::sim::StraightLinePlanner planner;
  mavnav::sim::MissionConfig config;
  double simulated = 0.0;
  double points = 0.0;
  for (auto _ : state) {
    const auto result = mavnav::sim::run_mission(mission, config, planner);
    simulated += result.simulated_s;
    points = result.score.total_points;
    benchmark::DoNotOptimize(result.energy_j);
  }
  state.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["points"] = points;
}

BENCHMARK_CAPTURE(BM_Mission, t4_1, "t4.1")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Mission, t4_2, "t4.2")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
