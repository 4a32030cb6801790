#include "mavnav/plan/grid_search.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <queue>

#include <fstream>
#include "mavnav/core/error.hpp"
#include "mavnav/map/map_io.hpp"
#include "mavnav/plan/scenario.hpp"
#include "test_support.hpp"

namespace mavnav::plan {
namespace {

using map::Index3;

bool sanitized() {
  return std::getenv("MAVNAV_SANITIZED") != nullptr;
}

// Independent reference: Dijkstra over explicit coordinates with the strict move rule, written
// without the planner's padded layout, stamps or heuristic.
double brute_dijkstra(const map::DistanceField& field, double r, const Index3& s, const Index3& t) {
  const map::VoxelGrid& grid = field.grid();
  const auto ok = [&](const Index3& v) {
    return grid.contains(v) && field.centre_clearance(v) > 0.0F && field.centre_clearance(v) >= r;
  };
  std::vector<double> dist(static_cast<std::size_t>(grid.voxel_count()),
                           std::numeric_limits<double>::infinity());
  using Item = std::pair<double, std::int64_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist[grid.linear_index(s)] = 0.0;
  open.emplace(0.0, grid.linear_index(s));
  while (!open.empty()) {
    const auto [d, i] = open.top();
    open.pop();
    if (d > dist[i]) continue;
    const Index3 v = grid.index_from_linear(i);
    if (v == t) return d;
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          bool allowed = true;
          for (int bz = std::min(0, dz); bz <= std::max(0, dz); ++bz) {
            for (int by = std::min(0, dy); by <= std::max(0, dy); ++by) {
              for (int bx = std::min(0, dx); bx <= std::max(0, dx); ++bx) {
                allowed = allowed && ok(v + Index3(bx, by, bz));
              }
            }
          }
          if (!allowed) continue;
          const double nd = d + std::sqrt(double(dx * dx + dy * dy + dz * dz));
          const std::int64_t j = grid.linear_index(v + Index3(dx, dy, dz));
          if (nd < dist[j]) {
            dist[j] = nd;
            open.emplace(nd, j);
          }
        }
      }
    }
  }
  return std::numeric_limits<double>::infinity();
}

// Independent verifier: every densely sampled point keeps clearance ≥ r (conservative field
// bound), first point = start, last = goal.
void expect_verified(const map::DistanceField& field, const PlanRequest& q, const PlanResult& r) {
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.reason;
  ASSERT_GE(r.waypoints.size(), 2U);
  EXPECT_EQ(r.waypoints.front(), q.start);
  EXPECT_EQ(r.waypoints.back(), q.goal);
  const double step = field.grid().resolution() / 8.0;
  for (std::size_t i = 1; i < r.waypoints.size(); ++i) {
    const Eigen::Vector3d a = r.waypoints[i - 1];
    const Eigen::Vector3d b = r.waypoints[i];
    const int samples = std::max(1, static_cast<int>((b - a).norm() / step));
    for (int s = 0; s <= samples; ++s) {
      const Eigen::Vector3d p = a + (b - a) * (double(s) / samples);
      ASSERT_GE(field.clearance(p) + 1e-9, std::max(q.radius_m, 1e-12))
          << "segment " << i << " at " << p.transpose();
    }
  }
  EXPECT_GE(r.min_clearance_m + 1e-9, q.radius_m);
}

TEST(GridSearch, AgreesWithBruteForceDijkstraOnRandomMaps) {
  int compared = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const map::VoxelGrid grid =
        test::random_grid(Index3(14, 12, 9), 0.12 + 0.03 * double(seed % 3), 0.0, seed, 0.5);
    const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
    GridSearch planner(field);
    map::SplitMix64 rng(seed * 31);
    for (int i = 0; i < 25; ++i) {
      const double r = (i % 3) * 0.3;
      const Index3 s(rng.integer(0, 13), rng.integer(0, 11), rng.integer(0, 8));
      const Index3 t(rng.integer(0, 13), rng.integer(0, 11), rng.integer(0, 8));
      PlanRequest q;
      q.start = grid.centre(s);
      q.goal = grid.centre(t);
      q.radius_m = r;
      const PlanResult got = planner.plan(q);
      const bool s_ok = field.centre_clearance(s) > 0 && field.centre_clearance(s) >= r;
      const bool t_ok = field.centre_clearance(t) > 0 && field.centre_clearance(t) >= r;
      if (!s_ok || !t_ok) {
        EXPECT_EQ(got.status, PlanStatus::kInvalidQuery);
        EXPECT_FALSE(got.reason.empty());
        continue;
      }
      const double expected = brute_dijkstra(field, r, s, t) * grid.resolution();
      if (std::isinf(expected)) {
        EXPECT_EQ(got.status, PlanStatus::kNoPath);
        EXPECT_EQ(got.stats.expanded, 0) << "unreachable goal should be answered without search";
        continue;
      }
      ++compared;
      ASSERT_EQ(got.status, PlanStatus::kOk) << got.reason;
      EXPECT_NEAR(got.length_m, expected, 1e-9);
      expect_verified(field, q, got);
    }
  }
  EXPECT_GT(compared, 30);
}

TEST(GridSearch, InvalidQueriesNameTheProblem) {
  map::VoxelGrid grid(Index3(20, 20, 10), 0.25, Eigen::Vector3d::Zero(), map::VoxelState::kFree);
  for (int z = 0; z < 10; ++z) {
    for (int y = 0; y < 20; ++y) grid.set_state(Index3(10, y, z), map::VoxelState::kOccupied);
  }
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  GridSearch planner(field);
  PlanRequest q;
  q.radius_m = 0.4;
  // Voxel-centre y and z, so the field's bound is exact here: the wall starts at x = 2.5.
  q.start = Eigen::Vector3d(1.0, 2.625, 1.375);
  q.goal = Eigen::Vector3d(2.45, 2.625, 1.375);
  PlanResult r = planner.plan(q);
  EXPECT_EQ(r.status, PlanStatus::kInvalidQuery);
  EXPECT_NE(r.reason.find("goal is 0.05 m from an obstacle, radius is 0.40 m"), std::string::npos)
      << r.reason;
  q.goal = Eigen::Vector3d(1.0, 2.5, std::nan(""));
  EXPECT_EQ(planner.plan(q).status, PlanStatus::kInvalidQuery);
  q.goal = Eigen::Vector3d(100.0, 2.5, 1.0);
  r = planner.plan(q);
  EXPECT_EQ(r.status, PlanStatus::kInvalidQuery);
  EXPECT_NE(r.reason.find("outside the map"), std::string::npos) << r.reason;
  // The wall splits the map: the far side is unreachable, answered without a search.
  q.goal = Eigen::Vector3d(4.0, 2.5, 1.25);
  r = planner.plan(q);
  EXPECT_EQ(r.status, PlanStatus::kNoPath);
  EXPECT_EQ(r.stats.expanded, 0);
  // Snapping moves a too-close goal to a traversable voxel and keeps the given endpoint.
  q.goal = Eigen::Vector3d(2.45, 2.625, 1.375);
  q.snap_distance_m = 0.5;  // the nearest centre with clearance ≥ 0.4 m is 0.575 m away
  EXPECT_EQ(planner.plan(q).status, PlanStatus::kInvalidQuery);
  q.snap_distance_m = 0.6;
  r = planner.plan(q);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.reason;
  EXPECT_EQ(r.waypoints.back(), q.goal);
  // Budgets stop the search.
  q.snap_distance_m = 0.0;
  q.goal = Eigen::Vector3d(1.125, 3.875, 1.375);
  q.budget.max_expansions = 3;
  EXPECT_EQ(planner.plan(q).status, PlanStatus::kBudgetExhausted);
}

TEST(GridSearch, SameQuerySameAnswerAcrossReuse) {
  const map::VoxelGrid grid = test::random_grid(Index3(30, 30, 10), 0.1, 0.0, 4, 0.25);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  GridSearch a(field);
  GridSearch b(field);
  PlanRequest q;
  q.radius_m = 0.0;
  q.start = grid.centre(Index3(1, 1, 1));
  q.goal = grid.centre(Index3(28, 27, 8));
  // Make sure both endpoints are free for the query.
  const PlanResult first = a.plan(q);
  for (int i = 0; i < 3; ++i) (void)a.plan(q);
  const PlanResult again = a.plan(q);
  const PlanResult fresh = b.plan(q);
  ASSERT_EQ(first.status, fresh.status);
  EXPECT_EQ(first.waypoints, again.waypoints);
  EXPECT_EQ(first.waypoints, fresh.waypoints);
}

// The Moving AI 3D benchmark: lengths must equal the published optima (relative 1e-6).
void run_scenarios(const std::string& name, int every) {
  const auto path = test::shared_data("movingai3d/" + name);
  MAVNAV_REQUIRE_SHARED(path);
  const ScenarioFile file = load_movingai_scenarios(path);
  const map::LoadedMap loaded = map::load_map(file.map_path);
  const map::DistanceField field(loaded.grid, map::UnknownPolicy::kOccupied);
  GridSearch planner(field);
  int ran = 0;
  for (std::size_t i = 0; i < file.scenarios.size(); i += every) {
    const Scenario& s = file.scenarios[i];
    PlanRequest q;
    q.start = s.start;
    q.goal = s.goal;
    q.radius_m = 0.0;
    // Tests never depend on wall time: only the (deterministic) expansion budget applies.
    q.budget.time_ms = std::numeric_limits<double>::infinity();
    const PlanResult r = planner.plan(q);
    ASSERT_EQ(r.status, PlanStatus::kOk) << name << " #" << i << ": " << r.reason;
    ASSERT_NEAR(r.length_m, s.optimal_length, 1e-6 * s.optimal_length) << name << " #" << i;
    ++ran;
  }
  ::testing::Test::RecordProperty("scenarios", ran);
}

TEST(MovingAi3d, SimpleAllScenariosOptimal) {
  run_scenarios("Simple.3dmap.3dscen", sanitized() ? 20 : 1);
}
TEST(MovingAi3d, ComplexSampleOptimal) {
  run_scenarios("Complex.3dmap.3dscen", sanitized() ? 200 : 10);
}
// DA1 and BC1 hold 62 M and 67 M voxels: a sample of 100 each keeps the suite short for now.
TEST(MovingAi3d, DA1SampleOptimal) {
  if (sanitized()) GTEST_SKIP() << "62 M-voxel map: run in the Release suite only";
  run_scenarios("DA1.3dmap.3dscen", 100);
}
TEST(MovingAi3d, BC1SampleOptimal) {
  if (sanitized()) GTEST_SKIP() << "67 M-voxel map: run in the Release suite only";
  run_scenarios("BC1.3dmap.3dscen", 100);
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
