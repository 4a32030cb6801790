// Any-angle planning against the grid optimum, and the seed report's planner as the baseline, on
// the same queries in one run: `astar` (26-connected optimum), `astar` + shortcut
// (path::shortcut), `theta` (Lazy Theta*), `classic` (the report's greedy walk, ray cast on) and
// `default` (pipeline::plan_route's default route: astar and theta, both shortcut and tautened, the
// shorter; its refinement time per path, median and p99, and share of the whole route).
// Data sets: Moving AI 3D scenarios (r = 0) and random queries on the EuRoC power plant
// (data/euroc_power_plant_2015.bt, r = 0.5 m; points with centre clearance ≥ r, in the start's
// component, ≥ 10 m apart). Per data set and planner: successes, mean length relative to astar's
// on the queries both solved, mean and worst min clearance, paths that violate r, ms per query.
//
//   mavnav_bench_anyangle [--benchmark_filter=euroc]   (MAVNAV_BENCH_EVERY=n: Moving AI sampling,
//                                                        MAVNAV_BENCH_QUERIES=n: power plant,
//                                                        MAVNAV_DATA=dir: the shared data)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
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
#include "mavnav/path/simplify.hpp"
#include "mavnav/pipeline/route.hpp"
#include "mavnav/plan/classic.hpp"
#include "mavnav/plan/grid_search.hpp"
#include "mavnav/plan/scenario.hpp"
#include "mavnav/plan/theta.hpp"

namespace {

using mavnav::plan::PlanRequest;
using mavnav::plan::PlanResult;
using mavnav::plan::PlanStatus;

struct Query {
  Eigen::Vector3d start;
  Eigen::Vector3d goal;
};

struct DataSet {
  std::string name;
  double radius_m = 0.0;
  std::unique_ptr<mavnav::map::VoxelGrid> grid;
  std::unique_ptr<mavnav::map::DistanceField> field;
  std::vector<Query> queries;
  std::vector<double> astar_length;  // per query, NaN when astar failed
};

using mavnav::bench::env_int;

// ../shared/data next to the checkout, or MAVNAV_DATA (a worktree's shared data lies elsewhere).
std::filesystem::path shared_data_dir() {
  const char* dir = std::getenv("MAVNAV_DATA");
  return dir != nullptr && *dir != '\0' ? std::filesystem::path(dir)
                                        : std::filesystem::path(MAVNAV_SHARED_DATA_DIR);
}

// One data set in memory at a time (BC1 with four planners' workspaces needs a few GB).
DataSet* load_cached(const std::string& name) {
  static std::unique_ptr<DataSet> loaded;
  if (loaded && loaded->name == name) return loaded.get();
  loaded.reset();
  auto data = std::make_unique<DataSet>();
  data->name = name;
  if (name == "euroc") {
    std::filesystem::path path =
        std::filesystem::path(MAVNAV_SOURCE_DIR) / "data" / "euroc_power_plant_2015.bt";
    if (!std::filesystem::exists(path)) {
      path = shared_data_dir() / "octomaps" / "euroc_power_plant_2015.bt";
    }
    if (!std::filesystem::exists(path)) return nullptr;
    data->radius_m = 0.5;
    data->grid = std::make_unique<mavnav::map::VoxelGrid>(mavnav::map::load_map(path).grid);
    data->field = std::make_unique<mavnav::map::DistanceField>(
        *data->grid, mavnav::map::UnknownPolicy::kOccupied);
    const int wanted = env_int("MAVNAV_BENCH_QUERIES", 100);
    for (const auto& [start, goal] :
         mavnav::bench::draw_connected_queries(*data->field, data->radius_m, wanted)) {
      data->queries.push_back({start, goal});
    }
  } else {
    const std::filesystem::path path = shared_data_dir() / "movingai3d" / (name + ".3dmap.3dscen");
    if (!std::filesystem::exists(path)) return nullptr;
    const mavnav::plan::ScenarioFile file = mavnav::plan::load_movingai_scenarios(path);
    data->grid =
        std::make_unique<mavnav::map::VoxelGrid>(mavnav::map::load_map(file.map_path).grid);
    data->field = std::make_unique<mavnav::map::DistanceField>(
        *data->grid, mavnav::map::UnknownPolicy::kOccupied);
    const int every = env_int("MAVNAV_BENCH_EVERY", 100);
    for (std::size_t i = 0; i < file.scenarios.size(); i += every) {
      data->queries.push_back({file.scenarios[i].start, file.scenarios[i].goal});
    }
  }
  loaded = std::move(data);
  return loaded.get();
}

// The same clearance figure for every planner: per segment the field's lower bound, raised to r
// where the swept-sphere test proves the segment clear at r (the bound alone is looser).
double certified_clearance(const std::vector<Eigen::Vector3d>& path,
                           const mavnav::map::DistanceField& field, double radius_m) {
  double worst = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < path.size(); ++i) {
    double bound = field.segment_min_clearance(path[i - 1], path[i]);
    if (bound < radius_m && field.segment_clear(path[i - 1], path[i], radius_m)) bound = radius_m;
    worst = std::min(worst, bound);
  }
  return worst;
}

std::map<std::string, double>& astar_ms() {
  static std::map<std::string, double> ms;
  return ms;
}

void BM_Planner(benchmark::State& state, const std::string& set, const std::string& planner) {
  DataSet* data = load_cached(set);
  if (data == nullptr) {
    state.SkipWithError(("missing data set " + set).c_str());
    return;
  }
  const mavnav::map::DistanceField& field = *data->field;
  std::unique_ptr<mavnav::plan::Planner> search;
  if (planner == "theta") {
    search = std::make_unique<mavnav::plan::LazyThetaStar>(field);
  } else if (planner == "theta-euclid") {
    search = std::make_unique<mavnav::plan::LazyThetaStar>(
        field, mavnav::plan::ThetaHeuristic::kEuclidean);
  } else if (planner == "classic") {
    mavnav::plan::ClassicOptions counted;  // its paths below r are counted, not dropped
    counted.accept_below_radius = true;
    search = std::make_unique<mavnav::plan::ClassicPlanner>(field, counted);
  } else {
    search = std::make_unique<mavnav::plan::GridSearch>(field);
  }
  const bool shortcut = planner == "astar+shortcut";
  const bool route_default = planner == "default";
  mavnav::pipeline::RefinePlanners refine_planners(field);
  std::vector<double> refine_ms;
  std::vector<double> refine_share;
  double refine_total_ms = 0.0;
  int from_theta = 0;
  {  // per-radius preparation outside the timing
    PlanRequest warm;
    warm.start = data->queries.front().start;
    warm.goal = warm.start;
    warm.radius_m = data->radius_m;
    (void)search->plan(warm);
  }
  if (planner == "astar") data->astar_length.assign(data->queries.size(), std::nan(""));
  int ok = 0;
  int compared = 0;
  int violations = 0;
  double ratio_sum = 0.0;
  double clearance_sum = 0.0;
  double worst_clearance = std::numeric_limits<double>::infinity();
  double seconds = 0.0;
  std::int64_t expanded = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < data->queries.size(); ++i) {
      PlanRequest q;
      q.start = data->queries[i].start;
      q.goal = data->queries[i].goal;
      q.radius_m = data->radius_m;
      q.budget.time_ms = std::numeric_limits<double>::infinity();
      const auto t0 = std::chrono::steady_clock::now();
      PlanResult r;
      if (route_default) {
        mavnav::pipeline::RouteOptions options;
        options.radius_m = q.radius_m;
        options.budget_ms = 1e9;
        const mavnav::pipeline::Route route = mavnav::pipeline::plan_route(
            *search, field, q.start, q.goal, options, &refine_planners);
        const double whole_ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        r = route.plan;
        if (route.path) {
          refine_ms.push_back(route.path->refine_ms);
          refine_share.push_back(route.path->refine_ms / std::max(whole_ms, 1e-9));
          refine_total_ms += route.path->refine_ms;
          from_theta += route.path->refined_from == "theta" ? 1 : 0;
        }
      } else {
        r = search->plan(q);
      }
      if (shortcut && r.status == PlanStatus::kOk) {
        r.waypoints = mavnav::path::shortcut(r.waypoints, field, q.radius_m);
        r.length_m = mavnav::plan::path_length(r.waypoints);
      }
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      expanded += r.stats.expanded;
      if (r.status != PlanStatus::kOk) continue;
      ++ok;
      const double clearance = certified_clearance(r.waypoints, field, q.radius_m);
      clearance_sum += clearance;
      worst_clearance = std::min(worst_clearance, clearance);
      if (!mavnav::path::verify(r.waypoints, q.start, q.goal, field, q.radius_m).empty()) {
        ++violations;
      }
      if (planner == "astar") data->astar_length[i] = r.length_m;
      if (i < data->astar_length.size() && std::isfinite(data->astar_length[i])) {
        ratio_sum += r.length_m / data->astar_length[i];
        ++compared;
      }
    }
  }
  const int n = static_cast<int>(data->queries.size());
  const double ms = seconds * 1e3 / std::max(1, n);
  state.counters["queries"] = n;
  state.counters["ok"] = ok;
  state.counters["len_vs_astar"] = compared > 0 ? ratio_sum / compared : std::nan("");
  state.counters["mean_min_clear_m"] = ok > 0 ? clearance_sum / ok : std::nan("");
  state.counters["worst_min_clear_m"] = worst_clearance;
  state.counters["violates_r"] = violations;
  state.counters["ms_per_query"] = ms;
  state.counters["expanded_per_query"] = static_cast<double>(expanded) / std::max(1, n);
  if (route_default && !refine_ms.empty()) {
    const auto quantile = [](std::vector<double> v, double q) {
      std::sort(v.begin(), v.end());
      return v[static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1];
    };
    state.counters["refine_ms_median"] = quantile(refine_ms, 0.5);
    state.counters["refine_ms_p99"] = quantile(refine_ms, 0.99);
    state.counters["refine_share_median"] = quantile(refine_share, 0.5);
    state.counters["refine_share_of_sum"] = refine_total_ms / (seconds * 1e3);
    state.counters["from_theta"] = from_theta;
  }
  if (planner == "astar") {
    astar_ms()[set] = ms;
  } else if (astar_ms().count(set) != 0) {
    state.counters["time_vs_astar"] = ms / std::max(astar_ms()[set], 1e-12);
  }
}

}  // namespace

int main(int argc, char** argv) {
  for (const std::string set : {"Simple", "Complex", "DA1", "BC1", "euroc"}) {
    for (const std::string planner :
         {"astar", "astar+shortcut", "theta", "theta-euclid", "classic", "default"}) {
      benchmark::RegisterBenchmark(("anyangle/" + set + "/" + planner).c_str(), BM_Planner, set,
                                   planner)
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
