#include "mavnav/plan/jps.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <queue>

#include "mavnav/core/error.hpp"
#include "mavnav/map/generate.hpp"
#include "mavnav/map/map_io.hpp"
#include "mavnav/plan/grid_search.hpp"
#include "mavnav/plan/scenario.hpp"
#include "test_support.hpp"

namespace mavnav::plan {
namespace {

using map::Index3;
constexpr double kInf = std::numeric_limits<double>::infinity();

bool sanitized() {
  return std::getenv("MAVNAV_SANITIZED") != nullptr;
}

bool traversable(const map::DistanceField& field, double r, const Index3& v) {
  return field.grid().contains(v) && field.centre_clearance(v) > 0.0F &&
         field.centre_clearance(v) >= r;
}

// The strict Moving AI rule, written out on coordinates: every voxel of the move's box is free.
bool move_legal(const map::DistanceField& field, double r, const Index3& v, const Index3& d) {
  for (int bz = std::min(0, d.z()); bz <= std::max(0, d.z()); ++bz) {
    for (int by = std::min(0, d.y()); by <= std::max(0, d.y()); ++by) {
      for (int bx = std::min(0, d.x()); bx <= std::max(0, d.x()); ++bx) {
        if (!traversable(field, r, v + Index3(bx, by, bz))) return false;
      }
    }
  }
  return true;
}

// Independent reference: plain Dijkstra over explicit coordinates (no padding, stamps, heuristic
// or pruning). Returns voxel units.
double brute_dijkstra(const map::DistanceField& field, double r, const Index3& s, const Index3& t) {
  const map::VoxelGrid& grid = field.grid();
  std::vector<double> dist(static_cast<std::size_t>(grid.voxel_count()), kInf);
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
          const Index3 step(dx, dy, dz);
          if (step == Index3::Zero() || !move_legal(field, r, v, step)) continue;
          const double nd = d + std::sqrt(double(dx * dx + dy * dy + dz * dz));
          const std::int64_t j = grid.linear_index(v + step);
          if (nd < dist[j]) {
            dist[j] = nd;
            open.emplace(nd, j);
          }
        }
      }
    }
  }
  return kInf;
}

// The waypoints (all voxel centres here) must be joined by straight runs of legal grid moves, and
// the runs' move costs must add up to `expected_voxels`.
void expect_grid_path(const map::DistanceField& field, double r, const PlanResult& result,
                      double expected_voxels) {
  const map::VoxelGrid& grid = field.grid();
  double cost = 0.0;
  for (std::size_t i = 1; i < result.waypoints.size(); ++i) {
    const Index3 a = grid.index_of(result.waypoints[i - 1]);
    const Index3 b = grid.index_of(result.waypoints[i]);
    ASSERT_EQ(grid.centre(a), result.waypoints[i - 1]);
    ASSERT_EQ(grid.centre(b), result.waypoints[i]);
    const Index3 delta = b - a;
    const int steps = delta.cwiseAbs().maxCoeff();
    ASSERT_GT(steps, 0);
    const Index3 unit = delta / steps;
    ASSERT_EQ(unit * steps, delta) << "segment " << i << " is not along a grid move";
    for (int k = 0; k < steps; ++k) {
      ASSERT_TRUE(move_legal(field, r, a + unit * k, unit)) << "segment " << i << " step " << k;
    }
    cost += steps * std::sqrt(double(unit.squaredNorm()));
  }
  EXPECT_NEAR(cost, expected_voxels, 1e-9 * std::max(1.0, expected_voxels));
}

// Densely sampled clearance ≥ r everywhere on the path, exact endpoints.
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

PlanRequest centre_query(const map::VoxelGrid& grid, const Index3& s, const Index3& t, double r) {
  PlanRequest q;
  q.start = grid.centre(s);
  q.goal = grid.centre(t);
  q.radius_m = r;
  q.budget.time_ms = kInf;  // tests never depend on wall time
  return q;
}

// Dense random clutter makes forced neighbours on every kind of ray; radii > 0 inflate it.
TEST(Jps, AgreesWithBruteForceDijkstraOnRandomMaps) {
  int compared = 0;
  int no_path = 0;
  for (std::uint64_t seed = 1; seed <= 18; ++seed) {
    const double occupied = 0.06 + 0.04 * double(seed % 6);  // 0.06 .. 0.26
    const map::VoxelGrid grid =
        test::random_grid(Index3(13, 11, 9), occupied, 0.03, seed * 7 + 1, 0.5);
    const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
    JumpPointSearch planner(field);
    JumpPointSearch unbounded(field, 1 << 30);
    JumpPointSearch canonical(field, 1);  // every ray stops after one step
    map::SplitMix64 rng(seed * 131);
    for (int i = 0; i < 48; ++i) {
      const double r = (i % 3) * 0.3;
      const Index3 s(rng.integer(0, 12), rng.integer(0, 10), rng.integer(0, 8));
      const Index3 t(rng.integer(0, 12), rng.integer(0, 10), rng.integer(0, 8));
      const PlanRequest q = centre_query(grid, s, t, r);
      const PlanResult got = planner.plan(q);
      if (!traversable(field, r, s) || !traversable(field, r, t)) {
        EXPECT_EQ(got.status, PlanStatus::kInvalidQuery);
        EXPECT_FALSE(got.reason.empty());
        continue;
      }
      const double expected = brute_dijkstra(field, r, s, t);
      if (std::isinf(expected)) {
        ++no_path;
        EXPECT_EQ(got.status, PlanStatus::kNoPath);
        EXPECT_EQ(got.stats.expanded, 0) << "unreachable goal should be answered without search";
        continue;
      }
      ++compared;
      ASSERT_EQ(got.status, PlanStatus::kOk) << "seed " << seed << " query " << i << got.reason;
      EXPECT_NEAR(got.length_m, expected * grid.resolution(), 1e-9 * std::max(1.0, expected))
          << "seed " << seed << " query " << i;
      if (s != t) expect_grid_path(field, r, got, expected);
      expect_verified(field, q, got);
      for (JumpPointSearch* variant : {&unbounded, &canonical}) {
        const PlanResult other = variant->plan(q);
        ASSERT_EQ(other.status, PlanStatus::kOk) << other.reason;
        EXPECT_NEAR(other.length_m, expected * grid.resolution(), 1e-9 * std::max(1.0, expected));
        if (s != t) expect_grid_path(field, r, other, expected);
      }
    }
  }
  EXPECT_GT(compared, 150);
  EXPECT_GT(no_path, 0);
}

// Structured clutter at several scales (walls with holes, pillars, slabs) exercises long rays
// that end at forced neighbours, which pure noise rarely produces.
TEST(Jps, AgreesWithBruteForceOnWallsAndPillars) {
  int compared = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    map::VoxelGrid grid(Index3(18, 16, 12), 0.5, Eigen::Vector3d::Zero(), map::VoxelState::kFree);
    map::SplitMix64 rng(seed);
    for (int k = 0; k < 10; ++k) {
      // An axis-aligned box of random size, some flat (walls/slabs), some thin (pillars).
      const Index3 lo(rng.integer(0, 17), rng.integer(0, 15), rng.integer(0, 11));
      const Index3 extent(rng.integer(1, 6), rng.integer(1, 6), rng.integer(1, 4));
      for (int z = lo.z(); z < std::min(12, lo.z() + extent.z()); ++z) {
        for (int y = lo.y(); y < std::min(16, lo.y() + extent.y()); ++y) {
          for (int x = lo.x(); x < std::min(18, lo.x() + extent.x()); ++x) {
            grid.set_state(Index3(x, y, z), map::VoxelState::kOccupied);
          }
        }
      }
    }
    const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
    JumpPointSearch planner(field);
    for (int i = 0; i < 16; ++i) {
      const Index3 s(rng.integer(0, 17), rng.integer(0, 15), rng.integer(0, 11));
      const Index3 t(rng.integer(0, 17), rng.integer(0, 15), rng.integer(0, 11));
      const double r = (i % 2) * 0.5;
      if (!traversable(field, r, s) || !traversable(field, r, t)) continue;
      const double expected = brute_dijkstra(field, r, s, t);
      const PlanResult got = planner.plan(centre_query(grid, s, t, r));
      if (std::isinf(expected)) {
        EXPECT_EQ(got.status, PlanStatus::kNoPath);
        continue;
      }
      ++compared;
      ASSERT_EQ(got.status, PlanStatus::kOk) << got.reason;
      EXPECT_NEAR(got.length_m, expected * 0.5, 1e-9 * std::max(1.0, expected))
          << "seed " << seed << " query " << i;
      if (s != t) expect_grid_path(field, r, got, expected);
    }
  }
  EXPECT_GT(compared, 60);
}

// Closed form: in empty space the optimum is the octile distance, and JPS reaches the goal with
// a handful of expansions (one body-diagonal ray, then a face-diagonal or straight one).
TEST(Jps, EmptySpaceIsOctileDistanceWithFewExpansions) {
  const map::VoxelGrid grid(Index3(40, 30, 20), 0.25, Eigen::Vector3d(-2.0, 1.0, 0.0),
                            map::VoxelState::kFree);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  JumpPointSearch jps(field, 1 << 30);  // unbounded rays
  const Index3 s(2, 3, 4);
  const Index3 t(37, 20, 9);  // |d| = (35, 17, 5): 5 body, 12 face, 18 straight moves
  const PlanRequest q = centre_query(grid, s, t, 0.0);
  const PlanResult r = jps.plan(q);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.reason;
  const double expected = (5 * std::sqrt(3.0) + 12 * std::sqrt(2.0) + 18) * 0.25;
  EXPECT_NEAR(r.length_m, expected, 1e-12);
  EXPECT_LE(r.stats.expanded, 3);
  EXPECT_LE(r.waypoints.size(), 4U);
  expect_verified(field, q, r);
}

// The same answers as A* on a realistic map, including a non-zero safety radius.
TEST(Jps, AgreesWithGridSearchOnGeneratedMaps) {
  for (const map::MapKind kind : {map::MapKind::kCity, map::MapKind::kIndoor}) {
    const map::VoxelGrid grid = map::generate_map({kind, 5, 0.5});
    const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
    JumpPointSearch jps(field);
    GridSearch astar(field);
    map::SplitMix64 rng(99);
    int compared = 0;
    const int queries = sanitized() ? 4 : 20;
    // Endpoints near random traversable voxel centres (a bounded number of draws).
    const auto pick = [&](double r) {
      Index3 v = Index3::Zero();
      for (int attempt = 0; attempt < 1000; ++attempt) {
        v = Index3(rng.integer(0, grid.size().x() - 1), rng.integer(0, grid.size().y() - 1),
                   rng.integer(1, std::min(grid.size().z() - 1, 14)));
        if (traversable(field, r, v)) break;
      }
      const double jitter = 0.2 * grid.resolution();
      return Eigen::Vector3d(grid.centre(v) + Eigen::Vector3d(rng.uniform(-jitter, jitter),
                                                              rng.uniform(-jitter, jitter),
                                                              rng.uniform(-jitter, jitter)));
    };
    for (int i = 0; i < queries; ++i) {
      PlanRequest q;
      q.radius_m = i % 2 == 0 ? 0.0 : 0.6;
      q.start = pick(q.radius_m);
      q.goal = pick(q.radius_m);
      q.budget.time_ms = kInf;
      const PlanResult a = astar.plan(q);
      const PlanResult j = jps.plan(q);
      ASSERT_EQ(j.status, a.status)
          << to_string(kind) << " #" << i << ": " << j.reason << " / " << a.reason;
      EXPECT_EQ(j.reason, a.reason);
      if (a.status != PlanStatus::kOk) continue;
      ++compared;
      EXPECT_NEAR(j.length_m, a.length_m, 1e-9 * a.length_m) << to_string(kind) << " #" << i;
      expect_verified(field, q, j);
    }
    EXPECT_GT(compared, queries / 3) << to_string(kind);
  }
}

TEST(Jps, StatusesAndBudgetsMatchGridSearch) {
  map::VoxelGrid grid(Index3(20, 20, 10), 0.25, Eigen::Vector3d::Zero(), map::VoxelState::kFree);
  for (int z = 0; z < 10; ++z) {
    for (int y = 0; y < 20; ++y) grid.set_state(Index3(10, y, z), map::VoxelState::kOccupied);
  }
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  JumpPointSearch jps(field);
  GridSearch astar(field);
  EXPECT_EQ(jps.name(), "jps");
  EXPECT_THROW(JumpPointSearch(field, 0), Error);
  PlanRequest q;
  q.radius_m = 0.4;
  q.start = Eigen::Vector3d(1.0, 2.625, 1.375);
  // Too close to the wall, NaN, outside, behind the wall, snapped: same status and words as A*.
  for (const Eigen::Vector3d& goal :
       {Eigen::Vector3d(2.45, 2.625, 1.375), Eigen::Vector3d(1.0, 2.5, std::nan("")),
        Eigen::Vector3d(100.0, 2.5, 1.0), Eigen::Vector3d(4.0, 2.5, 1.25)}) {
    q.goal = goal;
    const PlanResult j = jps.plan(q);
    const PlanResult a = astar.plan(q);
    EXPECT_NE(j.status, PlanStatus::kOk);
    EXPECT_EQ(j.status, a.status);
    EXPECT_EQ(j.reason, a.reason);
    EXPECT_EQ(j.stats.expanded, 0);
  }
  q.goal = Eigen::Vector3d(2.45, 2.625, 1.375);
  q.snap_distance_m = 0.6;
  PlanResult r = jps.plan(q);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.reason;
  EXPECT_EQ(r.waypoints.back(), q.goal);
  EXPECT_NEAR(r.length_m, astar.plan(q).length_m, 1e-12);
  // Start and goal in one voxel: through its centre, like A*, without expanding anything.
  q.snap_distance_m = 0.0;
  q.goal = q.start + Eigen::Vector3d(0.05, 0.0, 0.0);
  r = jps.plan(q);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.reason;
  EXPECT_NEAR(r.length_m, astar.plan(q).length_m, 1e-12);
  EXPECT_EQ(r.stats.expanded, 0);
  // The expansion budget stops the search after exactly that many expansions.
  q.goal = Eigen::Vector3d(1.125, 3.875, 1.375);
  q.budget.max_expansions = 1;
  r = jps.plan(q);
  EXPECT_EQ(r.status, PlanStatus::kBudgetExhausted);
  EXPECT_NE(r.reason.find("expansion budget"), std::string::npos) << r.reason;
  q.budget.max_expansions = 1000;
  EXPECT_EQ(jps.plan(q).status, PlanStatus::kOk);
}

TEST(Jps, SameQuerySameAnswerAcrossReuse) {
  const map::VoxelGrid grid = test::random_grid(Index3(30, 30, 10), 0.15, 0.0, 4, 0.25);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  JumpPointSearch a(field);
  JumpPointSearch b(field);
  map::SplitMix64 rng(3);
  std::vector<PlanRequest> queries;
  for (int i = 0; i < 8; ++i) {
    queries.push_back(centre_query(grid, Index3(rng.integer(0, 29), rng.integer(0, 29), 0),
                                   Index3(rng.integer(0, 29), rng.integer(0, 29), 9), 0.0));
    queries.back().snap_distance_m = 0.5;
  }
  std::vector<PlanResult> first;
  for (const auto& q : queries) first.push_back(a.plan(q));
  int ok = 0;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const PlanResult again = a.plan(queries[i]);
    const PlanResult fresh = b.plan(queries[queries.size() - 1 - i]);
    const PlanResult& fresh_first = first[queries.size() - 1 - i];
    EXPECT_EQ(first[i].status, again.status);
    EXPECT_EQ(first[i].waypoints, again.waypoints);
    EXPECT_EQ(first[i].stats.expanded, again.stats.expanded);
    EXPECT_EQ(fresh_first.waypoints, fresh.waypoints);
    ok += first[i].status == PlanStatus::kOk ? 1 : 0;
  }
  EXPECT_GT(ok, 2);
}

// The Moving AI 3D benchmark: lengths equal the published optima (8 decimals in the file).
void run_scenarios(const std::string& name, int every, int astar_every) {
  const auto path = test::shared_data("movingai3d/" + name);
  MAVNAV_REQUIRE_SHARED(path);
  const ScenarioFile file = load_movingai_scenarios(path);
  const map::LoadedMap loaded = map::load_map(file.map_path);
  const map::DistanceField field(loaded.grid, map::UnknownPolicy::kOccupied);
  JumpPointSearch planner(field);
  GridSearch astar(field);
  int ran = 0;
  for (std::size_t i = 0; i < file.scenarios.size(); i += every) {
    const Scenario& s = file.scenarios[i];
    PlanRequest q;
    q.start = s.start;
    q.goal = s.goal;
    q.radius_m = 0.0;
    q.budget.time_ms = kInf;
    const PlanResult r = planner.plan(q);
    ASSERT_EQ(r.status, PlanStatus::kOk) << name << " #" << i << ": " << r.reason;
    ASSERT_NEAR(r.length_m, s.optimal_length, 1e-8 + 1e-9 * s.optimal_length) << name << " #" << i;
    if (astar_every > 0 && i % (every * astar_every) == 0) {
      const PlanResult a = astar.plan(q);
      ASSERT_NEAR(r.length_m, a.length_m, 1e-9 * a.length_m) << name << " #" << i;
    }
    ++ran;
  }
  ::testing::Test::RecordProperty("scenarios", ran);
}

TEST(JpsMovingAi3d, SimpleAllScenariosOptimal) {
  run_scenarios("Simple.3dmap.3dscen", sanitized() ? 10 : 1, 50);
}
TEST(JpsMovingAi3d, ComplexSampleOptimal) {
  run_scenarios("Complex.3dmap.3dscen", sanitized() ? 100 : 10, 20);
}
TEST(JpsMovingAi3d, DA1SampleOptimal) {
  if (sanitized()) GTEST_SKIP() << "62 M-voxel map: run in the Release suite only";
  run_scenarios("DA1.3dmap.3dscen", 100, 0);
}
TEST(JpsMovingAi3d, BC1SampleOptimal) {
  if (sanitized()) GTEST_SKIP() << "67 M-voxel map: run in the Release suite only";
  run_scenarios("BC1.3dmap.3dscen", 100, 0);
}

}  // namespace
}  // namespace mavnav::plan
