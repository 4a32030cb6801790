// Grid planners on the same queries in one run: A* (`astar`), Jump Point Search (`jps`) and Lazy
// Theta* (`theta`).
// - Moving AI 3D benchmark (Warframe maps, r = 0): per map and planner, CPU time per scenario
//   (mean, median, p99; the thread's CPU clock, as the machine is shared), expansions per scenario
//   and per second (and, as warm_*, the mean time and rate of a second pass over the same
//   queries), scenarios whose length misses the published optimum (astar/jps; must be 0) and the
//   time ratio to astar on the same scenarios (of the means, and the median and p99 of the
//   per-query ratios); for theta also its line-of-sight tests per query and those of them that
//   its shortcuts (sum test, cell and voxel walks) left to DistanceField::segment_clear.
// - EuRoC power plant (data/euroc_power_plant_2015.bt, r = 0.5 m): 200 random connected queries
//   (centre clearance ≥ r, one component, ≥ 10 m apart, SplitMix64 seed 2015), same counters.
//
//   mavnav_bench_plan [--benchmark_filter=Complex]   (MAVNAV_BENCH_EVERY=n overrides the Moving AI
//                                                     sampling, MAVNAV_BENCH_QUERIES=n the
//                                                     power-plant query count)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "mavnav/map/distance_field.hpp"
#include "mavnav/map/generate.hpp"
#include "mavnav/map/map_io.hpp"
#include "mavnav/plan/grid_search.hpp"
#include "mavnav/plan/jps.hpp"
#include "mavnav/plan/scenario.hpp"
#include "mavnav/plan/theta.hpp"

namespace {

using mavnav::plan::PlanRequest;
using mavnav::plan::PlanResult;
using mavnav::plan::PlanStatus;

struct Query {
  Eigen::Vector3d start;
  Eigen::Vector3d goal;
  double optimal_length = -1.0;  // published optimum, < 0 when unknown
};

struct DataSet {
  std::string name;
  double radius_m = 0.0;
  std::unique_ptr<mavnav::map::VoxelGrid> grid;
  std::unique_ptr<mavnav::map::DistanceField> field;
  std::vector<Query> queries;
};

using mavnav::bench::env_int;

// One data set in memory at a time (the large maps need a few GB with the planners' workspaces).
DataSet* load_cached(const std::string& name, int every) {
  static std::unique_ptr<DataSet> loaded;
  if (loaded && loaded->name == name) return loaded.get();
  loaded.reset();
  auto data = std::make_unique<DataSet>();
  data->name = name;
  if (name == "euroc") {
    std::filesystem::path path =
        std::filesystem::path(MAVNAV_SOURCE_DIR) / "data" / "euroc_power_plant_2015.bt";
    if (!std::filesystem::exists(path)) return nullptr;
    data->radius_m = 0.5;
    data->grid = std::make_unique<mavnav::map::VoxelGrid>(mavnav::map::load_map(path).grid);
    data->field = std::make_unique<mavnav::map::DistanceField>(
        *data->grid, mavnav::map::UnknownPolicy::kOccupied);
    const int wanted = env_int("MAVNAV_BENCH_QUERIES", 200);
    for (const auto& [start, goal] :
         mavnav::bench::draw_connected_queries(*data->field, data->radius_m, wanted)) {
      data->queries.push_back({start, goal});
    }
  } else {
    const std::filesystem::path path =
        std::filesystem::path(MAVNAV_SHARED_DATA_DIR) / "movingai3d" / (name + ".3dmap.3dscen");
    if (!std::filesystem::exists(path)) return nullptr;
    const mavnav::plan::ScenarioFile file = mavnav::plan::load_movingai_scenarios(path);
    data->grid =
        std::make_unique<mavnav::map::VoxelGrid>(mavnav::map::load_map(file.map_path).grid);
    data->field = std::make_unique<mavnav::map::DistanceField>(
        *data->grid, mavnav::map::UnknownPolicy::kOccupied);
    for (std::size_t i = 0; i < file.scenarios.size(); i += every) {
      const auto& s = file.scenarios[i];
      data->queries.push_back({s.start, s.goal, s.optimal_length});
    }
  }
  loaded = std::move(data);
  return loaded.get();
}

// CPU time of this thread (ms): on a shared machine wall time mostly measures the other jobs.
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

// Milliseconds per query of astar, by data set, for the ratio counters of the planners after it:
// the mean, and each query's time (same query order).
std::map<std::string, double>& astar_ms() {
  static std::map<std::string, double> ms;
  return ms;
}
std::map<std::string, std::vector<double>>& astar_query_ms() {
  static std::map<std::string, std::vector<double>> ms;
  return ms;
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const auto k = static_cast<std::size_t>(std::ceil(q * double(values.size()))) - 1;
  return values[std::min(values.size() - 1, k)];
}

void BM_Queries(benchmark::State& state, const std::string& set, const std::string& planner,
                int every) {
  DataSet* data = load_cached(set, every);
  if (data == nullptr) {
    state.SkipWithError(("missing data set " + set).c_str());
    return;
  }
  std::unique_ptr<mavnav::plan::Planner> search;
  if (planner == "jps") {
    // Body-diagonal ray limit, for measuring it (docs/plan.md); the other rays run to their end.
    const char* limit = std::getenv("MAVNAV_JPS_BODY_LIMIT");
    mavnav::plan::JumpPointSearch::RayLimits limits;
    if (limit != nullptr) limits.body = std::atoi(limit);
    search = std::make_unique<mavnav::plan::JumpPointSearch>(*data->field, limits);
  } else if (planner == "theta") {
    search = std::make_unique<mavnav::plan::LazyThetaStar>(*data->field);
  } else {
    search = std::make_unique<mavnav::plan::GridSearch>(*data->field);
  }
  // The per-radius traversability is built once per planner; keep it out of the timing.
  {
    PlanRequest warm;
    warm.start = data->queries.front().start;
    warm.goal = warm.start;
    warm.radius_m = data->radius_m;
    (void)search->plan(warm);
  }
  std::int64_t expanded = 0;
  std::int64_t sight_checks = 0;
  std::int64_t sight_walks = 0;
  auto* theta = dynamic_cast<mavnav::plan::LazyThetaStar*>(search.get());
  int wrong = 0;
  int failed = 0;
  // One pass over the queries: per-query CPU ms into `ms`; `record` counts expansions, sight
  // tests and wrong answers (the first pass only, as the second repeats it exactly).
  const auto run_pass = [&](std::vector<double>& ms, bool record) {
    for (const Query& query : data->queries) {
      PlanRequest q;
      q.start = query.start;
      q.goal = query.goal;
      q.radius_m = data->radius_m;
      q.budget.time_ms = std::numeric_limits<double>::infinity();
      const double t0 = thread_cpu_ms();
      const PlanResult r = search->plan(q);
      ms.push_back(thread_cpu_ms() - t0);
      benchmark::DoNotOptimize(r.length_m);
      if (!record) continue;
      expanded += r.stats.expanded;
      if (theta != nullptr) {
        sight_checks += theta->last_sight_checks();
        sight_walks += theta->last_sight_walks();
      }
      if (r.status != PlanStatus::kOk) ++failed;
      if (planner != "theta" && query.optimal_length >= 0.0 &&
          (r.status != PlanStatus::kOk ||
           std::abs(r.length_m - query.optimal_length) > 1e-8 + 1e-9 * query.optimal_length)) {
        ++wrong;
      }
    }
  };
  std::vector<double> ms;
  for (auto _ : state) run_pass(ms, true);
  // The same queries again on the same planner: its workspace pages are now mapped, as they are
  // for every query after the first few of a long-running planner (the first pass pays the page
  // faults of first touch, up to a few hundred MB of zeroed pages on DA1 and BC1).
  std::vector<double> warm_ms;
  run_pass(warm_ms, false);
  double warm_total_ms = 0.0;
  for (const double t : warm_ms) warm_total_ms += t;
  state.counters["warm_ms_mean"] = warm_total_ms / std::max<double>(1.0, double(warm_ms.size()));
  state.counters["warm_expansions_per_s"] =
      double(expanded) / std::max(warm_total_ms * 1e-3, 1e-12);
  double total_ms = 0.0;
  for (const double t : ms) total_ms += t;
  const double n = std::max<double>(1.0, double(ms.size()));
  state.counters["queries"] = double(ms.size());
  state.counters["failed"] = failed;
  state.counters["ms_mean"] = total_ms / n;
  state.counters["ms_median"] = quantile(ms, 0.5);
  state.counters["ms_p99"] = quantile(ms, 0.99);
  state.counters["expanded_per_query"] = double(expanded) / n;
  state.counters["expansions_per_s"] = double(expanded) / std::max(total_ms * 1e-3, 1e-12);
  if (planner != "theta") state.counters["not_optimal"] = wrong;
  if (theta != nullptr) {
    // Line-of-sight tests per query, and those the shortcuts left to segment_clear.
    state.counters["sight_checks_per_query"] = double(sight_checks) / n;
    state.counters["sight_walks_per_query"] = double(sight_walks) / n;
  }
  if (planner == "astar") {
    astar_ms()[set] = total_ms / n;
    astar_query_ms()[set] = ms;
  } else if (astar_ms().count(set) != 0) {
    state.counters["time_vs_astar"] = (total_ms / n) / std::max(astar_ms()[set], 1e-12);
    // Per query: this planner's time over astar's on the same query (median and p99).
    const std::vector<double>& reference = astar_query_ms()[set];
    if (reference.size() == ms.size()) {
      std::vector<double> ratio(ms.size());
      for (std::size_t i = 0; i < ms.size(); ++i) ratio[i] = ms[i] / std::max(reference[i], 1e-6);
      state.counters["query_ratio_median"] = quantile(ratio, 0.5);
      state.counters["query_ratio_p99"] = quantile(ratio, 0.99);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::pair<std::string, int>> sets = {
      {"Simple", env_int("MAVNAV_BENCH_EVERY", 10)},
      {"Complex", env_int("MAVNAV_BENCH_EVERY", 10)},
      {"DA1", env_int("MAVNAV_BENCH_EVERY", 100)},
      {"BC1", env_int("MAVNAV_BENCH_EVERY", 100)},
      {"euroc", 1}};
  for (const auto& [set, every] : sets) {
    for (const std::string planner : {"astar", "jps", "theta"}) {
      benchmark::RegisterBenchmark(("plan/" + set + "/" + planner).c_str(), BM_Queries, set,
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
