// Grid planners on the Moving AI 3D benchmark (Warframe maps): A* (`astar`) against Jump Point
// Search (`jps`) on the same scenarios in one run. Per map and planner: wall time per scenario,
// expansions per scenario and per second, scenarios whose length misses the published optimum
// (must be 0), and for jps the speed-up over astar on the same scenarios.
//
//   mavnav_bench_plan [--benchmark_filter=Complex]   (MAVNAV_BENCH_EVERY=n overrides the sampling)
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mavnav/map/distance_field.hpp"
#include "mavnav/map/map_io.hpp"
#include "mavnav/plan/grid_search.hpp"
#include "mavnav/plan/jps.hpp"
#include "mavnav/plan/scenario.hpp"

namespace {

using mavnav::plan::PlanRequest;
using mavnav::plan::PlanResult;
using mavnav::plan::PlanStatus;

struct LoadedScenarios {
  mavnav::plan::ScenarioFile file;
  std::unique_ptr<mavnav::map::LoadedMap> map;
  std::unique_ptr<mavnav::map::DistanceField> field;
};

// One map in memory at a time (the large ones need a few GB with both planners' workspaces).
LoadedScenarios* load_cached(const std::string& name) {
  static std::string loaded_name;
  static std::unique_ptr<LoadedScenarios> loaded;
  if (loaded_name == name) return loaded.get();
  loaded.reset();
  loaded_name = name;
  const std::filesystem::path path =
      std::filesystem::path(MAVNAV_SHARED_DATA_DIR) / "movingai3d" / name;
  if (!std::filesystem::exists(path)) return nullptr;
  loaded = std::make_unique<LoadedScenarios>();
  loaded->file = mavnav::plan::load_movingai_scenarios(path);
  loaded->map =
      std::make_unique<mavnav::map::LoadedMap>(mavnav::map::load_map(loaded->file.map_path));
  loaded->field = std::make_unique<mavnav::map::DistanceField>(
      loaded->map->grid, mavnav::map::UnknownPolicy::kOccupied);
  return loaded.get();
}

// Seconds per scenario of astar, by map, for the speed-up counter of the jps run that follows.
std::map<std::string, double>& astar_seconds() {
  static std::map<std::string, double> seconds;
  return seconds;
}

void BM_Scenarios(benchmark::State& state, const std::string& name, const std::string& planner,
                  int every) {
  LoadedScenarios* data = load_cached(name);
  if (data == nullptr) {
    state.SkipWithError(("missing ../shared/data/movingai3d/" + name).c_str());
    return;
  }
  std::unique_ptr<mavnav::plan::Planner> search;
  if (planner == "jps") {
    const char* limit = std::getenv("MAVNAV_JPS_MAX_JUMP");
    search = limit == nullptr
                 ? std::make_unique<mavnav::plan::JumpPointSearch>(*data->field)
                 : std::make_unique<mavnav::plan::JumpPointSearch>(*data->field, std::atoi(limit));
  } else {
    search = std::make_unique<mavnav::plan::GridSearch>(*data->field);
  }
  // The per-radius traversability is built once per planner; keep it out of the timing.
  {
    PlanRequest warm;
    warm.start = data->file.scenarios.front().start;
    warm.goal = warm.start;
    (void)search->plan(warm);
  }
  std::int64_t expanded = 0;
  int scenarios = 0;
  int wrong = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < data->file.scenarios.size(); i += every) {
      const auto& s = data->file.scenarios[i];
      PlanRequest q;
      q.start = s.start;
      q.goal = s.goal;
      q.radius_m = 0.0;
      q.budget.time_ms = std::numeric_limits<double>::infinity();
      const auto t0 = std::chrono::steady_clock::now();
      const PlanResult r = search->plan(q);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      benchmark::DoNotOptimize(r.length_m);
      expanded += r.stats.expanded;
      ++scenarios;
      if (r.status != PlanStatus::kOk ||
          std::abs(r.length_m - s.optimal_length) > 1e-6 * s.optimal_length) {
        ++wrong;
      }
    }
  }
  const double per_scenario = seconds / std::max(1, scenarios);
  state.counters["scenarios"] = scenarios;
  state.counters["ms_per_scenario"] = per_scenario * 1e3;
  state.counters["expanded_per_scenario"] = double(expanded) / std::max(1, scenarios);
  state.counters["expansions_per_s"] = double(expanded) / std::max(seconds, 1e-12);
  state.counters["not_optimal"] = wrong;
  if (planner == "astar") {
    astar_seconds()[name] = per_scenario;
  } else if (astar_seconds().count(name) != 0) {
    state.counters["speedup_vs_astar"] = astar_seconds()[name] / per_scenario;
  }
}

int sampling(int fallback) {
  const char* every = std::getenv("MAVNAV_BENCH_EVERY");
  if (every == nullptr) return fallback;
  return std::max(1, std::atoi(every));
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::pair<std::string, int>> maps = {{"Simple.3dmap.3dscen", sampling(10)},
                                                         {"Complex.3dmap.3dscen", sampling(10)},
                                                         {"DA1.3dmap.3dscen", sampling(100)},
                                                         {"BC1.3dmap.3dscen", sampling(100)}};
  for (const auto& [name, every] : maps) {
    for (const std::string planner : {"astar", "jps"}) {
      const std::string label = name.substr(0, name.find('.'));
      benchmark::RegisterBenchmark(("plan/" + label + "/" + planner).c_str(), BM_Scenarios, name,
                                   planner, every)
          ->Iterations(1)
          ->Unit(benchmark::kMillisecond);
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
