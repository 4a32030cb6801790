// Optimality at scale: `astar` and `jps` against the published optimal lengths of the Moving AI 3D
// benchmark (Brewer & Sturtevant 2018), on scenarios spread evenly over each scenario file (counts
// in scenario_count below). Each map is loaded and its distance field built once, for both
// planners.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "mavnav/core/error.hpp"
#include "mavnav/map/map_io.hpp"
#include "mavnav/plan/grid_search.hpp"
#include "mavnav/plan/jps.hpp"
#include "mavnav/plan/scenario.hpp"
#include "reference.hpp"
#include "test_support.hpp"

namespace mavnav::plan {
namespace {

struct LoadedBenchmark {
  ScenarioFile file;
  map::LoadedMap map;
  std::unique_ptr<map::DistanceField> field;
};

// One map in memory at a time: the two large ones need ≈ 3 GB each with both planners'
// workspaces, and every test below uses a single map.
const LoadedBenchmark& load_benchmark(const std::filesystem::path& path) {
  static std::filesystem::path loaded_path;
  static std::unique_ptr<LoadedBenchmark> loaded;
  if (!loaded || loaded_path != path) {
    loaded.reset();
    auto data = std::make_unique<LoadedBenchmark>();
    data->file = load_movingai_scenarios(path);
    data->map = map::load_map(data->file.map_path);
    data->field =
        std::make_unique<map::DistanceField>(data->map.grid, map::UnknownPolicy::kOccupied);
    loaded = std::move(data);
    loaded_path = path;
  }
  return *loaded;
}

// The published lengths have 8 decimals: equal within their rounding plus float noise.
double tolerance(double optimal) {
  return 1e-8 + 1e-9 * optimal;
}

// Runs every `shards`-th of the `count` evenly spread scenarios, from the `shard`-th on: the
// large maps run as two tests of half each, which ctest runs in parallel.
void run_scenarios(const std::string& name, std::size_t count, std::size_t shard = 0,
                   std::size_t shards = 1) {
  const auto path = test::shared_data("movingai3d/" + name);
  MAVNAV_REQUIRE_SHARED(path);
  const LoadedBenchmark& data = load_benchmark(path);
  GridSearch astar(*data.field);
  JumpPointSearch jps(*data.field);
  const auto spread = test::evenly_spread(data.file.scenarios.size(), count);
  std::vector<std::size_t> indices;
  for (std::size_t k = shard; k < spread.size(); k += shards) indices.push_back(spread[k]);
  double astar_s = 0.0;
  double jps_s = 0.0;
  for (const std::size_t i : indices) {
    const Scenario& s = data.file.scenarios[i];
    PlanRequest q;
    q.start = s.start;
    q.goal = s.goal;
    q.radius_m = 0.0;
    // Tests never depend on wall time: only the (deterministic) expansion budget applies.
    q.budget.time_ms = std::numeric_limits<double>::infinity();
    // CPU time: the wall clock of a shared machine says little.
    const std::clock_t t0 = std::clock();
    const PlanResult a = astar.plan(q);
    const std::clock_t t1 = std::clock();
    const PlanResult j = jps.plan(q);
    const std::clock_t t2 = std::clock();
    astar_s += double(t1 - t0) / CLOCKS_PER_SEC;
    jps_s += double(t2 - t1) / CLOCKS_PER_SEC;
    ASSERT_EQ(a.status, PlanStatus::kOk) << name << " #" << i << ": " << a.reason;
    ASSERT_NEAR(a.length_m, s.optimal_length, tolerance(s.optimal_length)) << name << " #" << i;
    ASSERT_EQ(j.status, PlanStatus::kOk) << name << " #" << i << ": " << j.reason;
    ASSERT_NEAR(j.length_m, s.optimal_length, tolerance(s.optimal_length)) << name << " #" << i;
  }
  EXPECT_EQ(spread.size(), std::min(count, data.file.scenarios.size()));
  EXPECT_EQ(indices.size(), (spread.size() + shards - 1 - shard) / shards);
  ::testing::Test::RecordProperty("scenarios", static_cast<int>(indices.size()));
  std::printf(
      "[ info     ] %s: %zu scenarios optimal (shard %zu of %zu), CPU astar %.2f s, jps %.2f s\n",
      name.c_str(), indices.size(), shard + 1, shards, astar_s, jps_s);
}

// How many scenarios of a map to run: all 10,000 of Simple and 1,000 of Complex in Release; of
// the large maps DA1 and BC1 (62 M and 67 M voxels, A* takes ≈ 40–110 ms of CPU per scenario
// there) 100 each, which keeps the whole suite near a minute of CPU — or 1,000 each with
// MAVNAV_MOVINGAI_FULL=1 (≈ 4 min of CPU more). Under the sanitizers a twentieth of the small maps
// and none of the large ones (their fields alone take minutes there).
std::size_t scenario_count(const std::string& map_name) {
  const bool large = map_name == "DA1" || map_name == "BC1";
  if (test::sanitized()) {
    std::printf("[ info     ] MAVNAV_SANITIZED: reduced %s sample\n", map_name.c_str());
    return large ? 0 : (map_name == "Simple" ? 500 : 50);
  }
  if (large) {
    if (std::getenv("MAVNAV_MOVINGAI_FULL") != nullptr) return 1'000;
    std::printf("[ info     ] %s: 100 scenarios (MAVNAV_MOVINGAI_FULL=1 runs 1,000)\n",
                map_name.c_str());
    return 100;
  }
  return map_name == "Simple" ? 10'000 : 1'000;
}

TEST(MovingAi3d, SimpleScenariosOptimal) {
  run_scenarios("Simple.3dmap.3dscen", scenario_count("Simple"));
}
TEST(MovingAi3d, ComplexScenariosOptimal) {
  run_scenarios("Complex.3dmap.3dscen", scenario_count("Complex"));
}
TEST(MovingAi3d, DA1ScenariosOptimalFirstShard) {
  if (test::sanitized()) GTEST_SKIP() << "62 M-voxel map under the sanitizers: Release suite only";
  run_scenarios("DA1.3dmap.3dscen", scenario_count("DA1"), 0, 2);
}
TEST(MovingAi3d, DA1ScenariosOptimalSecondShard) {
  if (test::sanitized()) GTEST_SKIP() << "62 M-voxel map under the sanitizers: Release suite only";
  run_scenarios("DA1.3dmap.3dscen", scenario_count("DA1"), 1, 2);
}
TEST(MovingAi3d, BC1ScenariosOptimalFirstShard) {
  if (test::sanitized()) GTEST_SKIP() << "67 M-voxel map under the sanitizers: Release suite only";
  run_scenarios("BC1.3dmap.3dscen", scenario_count("BC1"), 0, 2);
}
TEST(MovingAi3d, BC1ScenariosOptimalSecondShard) {
  if (test::sanitized()) GTEST_SKIP() << "67 M-voxel map under the sanitizers: Release suite only";
  run_scenarios("BC1.3dmap.3dscen", scenario_count("BC1"), 1, 2);
}

TEST(MovingAi3d, EvenlySpreadCoversTheFile) {
  // Hand-worked: 10 of 25 → ⌊k·2.5⌋.
  EXPECT_EQ(test::evenly_spread(25, 10),
            (std::vector<std::size_t>{0, 2, 5, 7, 10, 12, 15, 17, 20, 22}));
  EXPECT_EQ(test::evenly_spread(3, 10), (std::vector<std::size_t>{0, 1, 2}));
}

TEST(MovingAi3d, ScenarioParserRejectsMalformedFiles) {
  const auto path = test::temp_path("bad.3dscen");
  { std::ofstream(path) << "version 1\nmap.3dmap\n1 2 3 4 5 6 7\n"; }
  EXPECT_THROW((void)load_movingai_scenarios(path), Error);
  { std::ofstream(path) << "version 2\n"; }
  EXPECT_THROW((void)load_movingai_scenarios(path), Error);
}

}  // namespace
}  // namespace mavnav::plan
