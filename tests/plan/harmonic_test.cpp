// The `harmonic` planner: descent reaches the goal in hand-made scenes that trap naive potential
// fields, it succeeds exactly where astar does (no local minima) on random maps, the solved field
// satisfies the discrete mean-value property it claims, every path passes the verifier, a cached
// re-plan equals a fresh solve, budgets stop a solve with a reason, and the result does not depend
// on the thread count.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "mavnav/core/error.hpp"
#include "mavnav/map/distance_field.hpp"
#include "mavnav/map/map_io.hpp"
#include "mavnav/path/simplify.hpp"
#include "mavnav/plan/grid_search.hpp"
#include "mavnav/plan/harmonic.hpp"
#include "mavnav/plan/scenario.hpp"
#include "reference.hpp"
#include "test_support.hpp"

namespace mavnav::plan {
namespace {

using map::Index3;
using test::request;

// Settings whose window is always the whole grid (so two solves for one goal are the same
// problem whatever the start).
HarmonicSettings whole_grid() {
  HarmonicSettings s;
  s.min_margin_voxels = 100000;
  return s;
}

// A perfect maze of 1-voxel corridors (cells at odd coordinates) in one voxel layer, carved by a
// deterministic depth-first search.
map::VoxelGrid maze_map(int cells, std::uint64_t seed) {
  const int n = 2 * cells + 1;
  map::VoxelGrid grid(Index3(n, n, 1), 0.5, Eigen::Vector3d::Zero(), map::VoxelState::kOccupied);
  std::vector<char> carved(static_cast<std::size_t>(cells * cells), 0);
  SplitMix64 rng(seed);
  std::vector<std::pair<int, int>> stack{{0, 0}};
  carved[0] = 1;
  const auto open = [&](int x, int y) { grid.set_state(Index3(x, y, 0), map::VoxelState::kFree); };
  open(1, 1);
  while (!stack.empty()) {
    const auto [cx, cy] = stack.back();
    std::vector<std::pair<int, int>> next;
    for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
      const int nx = cx + dx;
      const int ny = cy + dy;
      if (nx >= 0 && ny >= 0 && nx < cells && ny < cells && carved[ny * cells + nx] == 0) {
        next.emplace_back(nx, ny);
      }
    }
    if (next.empty()) {
      stack.pop_back();
      continue;
    }
    const auto [nx, ny] = next[rng.integer(0, static_cast<int>(next.size()) - 1)];
    carved[ny * cells + nx] = 1;
    open(2 * cx + 1 + (nx - cx), 2 * cy + 1 + (ny - cy));
    open(2 * nx + 1, 2 * ny + 1);
    stack.emplace_back(nx, ny);
  }
  return grid;
}

// Breadth-first distances (face moves) from `from` over the free voxels of one layer.
std::vector<int> layer_distances(const map::VoxelGrid& grid, const Index3& from) {
  std::vector<int> dist(static_cast<std::size_t>(grid.voxel_count()), -1);
  std::vector<Index3> queue{from};
  dist[grid.linear_index(from)] = 0;
  for (std::size_t k = 0; k < queue.size(); ++k) {
    const Index3 v = queue[k];
    for (const Index3& d : {Index3(1, 0, 0), Index3(-1, 0, 0), Index3(0, 1, 0), Index3(0, -1, 0)}) {
      const Index3 w = v + d;
      if (!grid.contains(w) || grid.state(w) != map::VoxelState::kFree ||
          dist[grid.linear_index(w)] >= 0) {
        continue;
      }
      dist[grid.linear_index(w)] = dist[grid.linear_index(v)] + 1;
      queue.push_back(w);
    }
  }
  return dist;
}

TEST(Harmonic, RegisteredByName) {
  const map::VoxelGrid grid(Index3(4, 4, 4), 1.0, Eigen::Vector3d::Zero(), map::VoxelState::kFree);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  const auto names = planner_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "harmonic"), names.end());
  const auto planner = make_planner("harmonic", field);
  ASSERT_NE(planner, nullptr);
  EXPECT_EQ(planner->name(), "harmonic");
}

TEST(Harmonic, OpenBoxReachesTheGoal) {
  const map::VoxelGrid grid(Index3(30, 24, 16), 0.25, Eigen::Vector3d::Zero(),
                            map::VoxelState::kFree);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  HarmonicPlanner planner(field);
  const PlanRequest q = request({1.03, 1.1, 1.2}, {6.4, 4.7, 2.8}, 0.5);
  const PlanResult r = planner.plan(q);
  test::expect_any_angle_verified(field, q, r);
  EXPECT_GT(r.stats.expanded, 0);
  EXPECT_FALSE(planner.last_report().cached);
  // In open space the streamline is taken: off the grid, shorter than astar's grid optimum.
  EXPECT_TRUE(planner.last_report().streamline) << planner.last_report().streamline_stop;
  GridSearch astar(field);
  const PlanResult a = astar.plan(q);
  ASSERT_EQ(a.status, PlanStatus::kOk);
  EXPECT_LT(r.length_m, a.length_m);
  // The grid ascent alone is a grid path, so no shorter than astar's optimum.
  HarmonicSettings grid_only;
  grid_only.streamline = false;
  HarmonicPlanner grid_planner(field, grid_only);
  const PlanResult g = grid_planner.plan(q);
  test::expect_any_angle_verified(field, q, g);
  EXPECT_FALSE(grid_planner.last_report().streamline);
  EXPECT_GE(g.length_m + 1e-9, a.length_m);
}

// The mean-value property the descent relies on, checked voxel by voxel against traversability
// written out in the test: every solved voxel holds the mean of its six face neighbours (0 where
// not traversable or outside the window), within the solve's tolerance; the goal is 1 and every
// other voxel below it.
TEST(Harmonic, SolvedFieldIsDiscreteHarmonic) {
  const map::VoxelGrid grid = test::random_grid(Index3(16, 14, 10), 0.2, 0.0, 7, 0.5);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  HarmonicSettings settings = whole_grid();
  settings.tolerance = 1e-11;
  HarmonicPlanner planner(field, settings);
  GridSearch astar(field);
  const double r = 0.0;
  const auto pairs = test::connected_pairs(field, astar, r, 1, 3, 3.0);
  ASSERT_EQ(pairs.size(), 1U);
  const auto [s, t] = pairs[0];
  const PlanRequest q = request(grid.centre(s), grid.centre(t), r);
  test::expect_any_angle_verified(field, q, planner.plan(q));
  int solved = 0;
  for (int z = 0; z < grid.size().z(); ++z) {
    for (int y = 0; y < grid.size().y(); ++y) {
      for (int x = 0; x < grid.size().x(); ++x) {
        const Index3 v(x, y, z);
        const double here = planner.psi(t, r, v);
        if (v == t) {
          EXPECT_EQ(here, 1.0);
          continue;
        }
        if (!test::traversable(field, r, v)) {
          EXPECT_EQ(here, 0.0);
          continue;
        }
        EXPECT_LT(here, 1.0);
        if (here == 0.0) continue;  // another component
        double sum = 0.0;
        for (int axis = 0; axis < 3; ++axis) {
          for (const int step : {-1, 1}) {
            Index3 w = v;
            w[axis] += step;
            if (test::traversable(field, r, w)) sum += planner.psi(t, r, w);
          }
        }
        EXPECT_NEAR(here, sum / 6.0, 1e-8 * here) << v.transpose();
        ++solved;
      }
    }
  }
  EXPECT_EQ(solved + 1, planner.last_report().solved_voxels);
}

// The coarse-grid corrections (coarse_levels) change how Gauss–Seidel gets there, not what it
// converges to: on a hand-made room split by a wall with one door and a pillar, both solves meet
// the discrete mean-value property voxel by voxel to the same precision (checked against
// traversability written here), agree with each other, and give the same verified grid ascent;
// the finest level needs fewer sweeps with the corrections.
TEST(Harmonic, MultigridConvergesToThePlainSolution) {
  map::VoxelGrid grid(Index3(32, 28, 16), 0.25, Eigen::Vector3d::Zero(), map::VoxelState::kFree);
  const auto blocked = [](const Index3& v) {
    const bool wall = v.x() == 15 && !(v.y() >= 20 && v.y() < 23 && v.z() >= 5 && v.z() < 9);
    const bool pillar = v.x() >= 6 && v.x() < 10 && v.y() >= 8 && v.y() < 12;
    return wall || pillar;
  };
  for (int z = 0; z < 16; ++z) {
    for (int y = 0; y < 28; ++y) {
      for (int x = 0; x < 32; ++x) {
        if (blocked(Index3(x, y, z))) grid.set_state(Index3(x, y, z), map::VoxelState::kOccupied);
      }
    }
  }
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  const double r = 0.0;
  const Index3 start(3, 3, 3);
  const Index3 goal(27, 4, 10);
  const PlanRequest q = request(grid.centre(start), grid.centre(goal), r);
  HarmonicSettings settings = whole_grid();
  settings.tolerance = 1e-11;
  settings.streamline = false;
  settings.coarse_levels = 0;
  HarmonicPlanner plain(field, settings);
  settings.coarse_levels = 3;
  HarmonicPlanner multigrid(field, settings);
  const PlanResult a = plain.plan(q);
  const PlanResult b = multigrid.plan(q);
  test::expect_any_angle_verified(field, q, a);
  test::expect_any_angle_verified(field, q, b);
  EXPECT_EQ(plain.last_report().coarse_sweeps, 0);
  EXPECT_GT(multigrid.last_report().coarse_sweeps, 0);
  EXPECT_LT(multigrid.last_report().sweeps, plain.last_report().sweeps);
  EXPECT_EQ(multigrid.last_report().solved_voxels, plain.last_report().solved_voxels);
  for (const HarmonicPlanner* planner : {&plain, &multigrid}) {
    EXPECT_LT(planner->last_report().last_change, settings.tolerance);
    for (int z = 0; z < 16; ++z) {
      for (int y = 0; y < 28; ++y) {
        for (int x = 0; x < 32; ++x) {
          const Index3 v(x, y, z);
          const double here = planner->psi(goal, r, v);
          if (v == goal) {
            EXPECT_EQ(here, 1.0);
            continue;
          }
          if (blocked(v)) {
            EXPECT_EQ(here, 0.0) << v.transpose();
            continue;
          }
          double sum = 0.0;
          for (int axis = 0; axis < 3; ++axis) {
            for (const int step : {-1, 1}) {
              Index3 w = v;
              w[axis] += step;
              if (grid.contains(w) && !blocked(w)) sum += planner->psi(goal, r, w);
            }
          }
          ASSERT_GT(here, 0.0) << v.transpose();
          EXPECT_NEAR(here, sum / 6.0, 1e-8 * here) << v.transpose();
          EXPECT_NEAR(here, plain.psi(goal, r, v), 1e-7 * here) << v.transpose();
        }
      }
    }
  }
  EXPECT_EQ(b.waypoints, a.waypoints);
  EXPECT_NEAR(b.length_m, a.length_m, 1e-12);
}

TEST(Harmonic, EscapesTheCupThatTrapsAGreedyField) {
  const map::VoxelGrid grid = test::cup_map();
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  const double r = 0.0;
  const Index3 start(14, 12, 4);
  const Index3 goal(26, 12, 4);
  // The naive field: descend the Euclidean distance to the goal over legal moves.
  {
    Index3 v = start;
    for (int step = 0; step < 200; ++step) {
      Index3 best = v;
      for (int dz = -1; dz <= 1; ++dz) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const Index3 d(dx, dy, dz);
            if (d == Index3::Zero() || !test::move_legal(field, r, v, d)) continue;
            if ((v + d - goal).squaredNorm() < (best - goal).squaredNorm()) best = v + d;
          }
        }
      }
      if (best == v) break;
      v = best;
    }
    ASSERT_NE(v, goal) << "the scene must trap a greedy descent";
    EXPECT_EQ(v.x(), 17);  // stuck against the cup's closed end
  }
  HarmonicPlanner planner(field);
  const PlanRequest q = request(grid.centre(start), grid.centre(goal), r);
  const PlanResult res = planner.plan(q);
  test::expect_any_angle_verified(field, q, res);
  // Out of the cup's mouth and around it: at least the way round the outside of a wall.
  double leftmost = 1e9;
  for (const auto& p : res.waypoints) leftmost = std::min(leftmost, p.x());
  EXPECT_LT(leftmost, 8 * 0.25);
}

// The maze's farthest corridor voxel from the start is so deep that its ψ is below the smallest
// normal double (ψ falls by ≈ 0.17 per corridor voxel): the extended-precision field still
// resolves it, and the descent follows the maze's only path.
TEST(Harmonic, SolvesADeepMaze) {
  const map::VoxelGrid grid = maze_map(25, 5);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  const Index3 start(1, 1, 0);
  const std::vector<int> dist = layer_distances(grid, start);
  const auto far = std::max_element(dist.begin(), dist.end()) - dist.begin();
  const Index3 goal = grid.index_from_linear(far);
  ASSERT_GT(dist[far], 450);
  HarmonicSettings grid_only;
  grid_only.streamline = false;
  HarmonicPlanner planner(field, grid_only);
  GridSearch astar(field);
  const PlanRequest q = request(grid.centre(start), grid.centre(goal), 0.0);
  const PlanResult a = astar.plan(q);
  ASSERT_EQ(a.status, PlanStatus::kOk) << a.reason;
  const PlanResult r = planner.plan(q);
  test::expect_any_angle_verified(field, q, r);
  // With the streamline the answer is still verified (whichever descent it took).
  HarmonicPlanner with_streamline(field);
  test::expect_any_angle_verified(field, q, with_streamline.plan(q));
  EXPECT_LT(planner.log10_psi(goal, 0.0, start), std::log10(std::numeric_limits<double>::min()));
  // In 1-voxel corridors only face moves are legal and a strictly rising walk cannot enter a dead
  // end and come back, so the descent is the maze's only path: dist voxels long.
  EXPECT_NEAR(r.length_m, dist[far] * grid.resolution(), 1e-9);
  EXPECT_NEAR(r.length_m, a.length_m, 1e-9);
}

// No local minima: over random maps, radii and queries, harmonic succeeds exactly when astar does,
// and is no_path exactly when astar is.
TEST(Harmonic, SucceedsExactlyWhereAstarDoes) {
  int found = 0;
  int unreachable = 0;
  int streamlines = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const map::VoxelGrid grid = test::random_grid(Index3(14, 12, 9), 0.3, 0.0, seed, 0.5);
    const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
    HarmonicPlanner planner(field);
    const auto astar = make_planner("astar", field);
    SplitMix64 rng(seed * 77);
    for (int k = 0; k < 16; ++k) {
      const double r = k % 3 == 0 ? 0.25 : 0.0;
      Index3 s;
      Index3 t;
      do {
        s = Index3(rng.integer(0, 13), rng.integer(0, 11), rng.integer(0, 8));
      } while (!test::traversable(field, r, s));
      do {
        t = Index3(rng.integer(0, 13), rng.integer(0, 11), rng.integer(0, 8));
      } while (!test::traversable(field, r, t));
      const PlanRequest q = request(grid.centre(s), grid.centre(t), r);
      const PlanResult a = astar->plan(q);
      const PlanResult h = planner.plan(q);
      ASSERT_EQ(h.status, a.status) << "seed " << seed << " query " << k << ": " << h.reason;
      if (a.status == PlanStatus::kOk) {
        test::expect_any_angle_verified(field, q, h);
        // The grid ascent is a grid path (no shorter than astar); the streamline is not.
        if (!planner.last_report().streamline) {
          EXPECT_GE(h.length_m + 1e-9, a.length_m);
        }
        streamlines += planner.last_report().streamline ? 1 : 0;
        ++found;
      } else {
        ASSERT_EQ(a.status, PlanStatus::kNoPath);
        EXPECT_TRUE(h.waypoints.empty());
        ++unreachable;
      }
    }
  }
  EXPECT_GT(found, 20);
  EXPECT_GE(unreachable, 2);
  ::testing::Test::RecordProperty("streamlines", streamlines);
  std::printf("[ info     ] %d of %d paths are streamlines\n", streamlines, found);
}

TEST(Harmonic, UnreachableAndInvalidQueries) {
  map::VoxelGrid grid(Index3(20, 20, 10), 0.25, Eigen::Vector3d::Zero(), map::VoxelState::kFree);
  for (int z = 0; z < 10; ++z) {
    for (int y = 0; y < 20; ++y) grid.set_state(Index3(10, y, z), map::VoxelState::kOccupied);
  }
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  HarmonicPlanner planner(field);
  PlanResult r = planner.plan(request({1.0, 2.5, 1.25}, {4.0, 2.5, 1.25}, 0.0));
  EXPECT_EQ(r.status, PlanStatus::kNoPath);
  EXPECT_NE(r.reason.find("different connected regions"), std::string::npos) << r.reason;
  EXPECT_EQ(r.stats.expanded, 0);
  r = planner.plan(request({2.6, 2.5, 1.25}, {1.0, 2.5, 1.25}, 0.0));
  EXPECT_EQ(r.status, PlanStatus::kInvalidQuery);
  r = planner.plan(request({1.0, 2.5, 1.25}, {1.0, 0.5, 1.25}, -1.0));
  EXPECT_EQ(r.status, PlanStatus::kInvalidQuery);
}

TEST(Harmonic, CachedReplanEqualsAFreshSolve) {
  const map::VoxelGrid grid = test::random_grid(Index3(18, 16, 10), 0.15, 0.0, 11, 0.5);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  GridSearch astar(field);
  const double r = 0.0;
  const auto pairs = test::connected_pairs(field, astar, r, 3, 21, 3.0);
  ASSERT_EQ(pairs.size(), 3U);
  const Index3 goal = pairs[0].second;
  HarmonicPlanner cached(field, whole_grid());
  const PlanRequest first = request(grid.centre(pairs[0].first), grid.centre(goal), r);
  const PlanResult r0 = cached.plan(first);
  test::expect_any_angle_verified(field, first, r0);
  EXPECT_GT(r0.stats.expanded, 0);
  for (const auto& [s, unused] : {pairs[1], pairs[2]}) {
    const PlanRequest q = request(grid.centre(s), grid.centre(goal), r);
    const PlanResult again = cached.plan(q);
    test::expect_any_angle_verified(field, q, again);
    EXPECT_TRUE(cached.last_report().cached);
    EXPECT_EQ(again.stats.expanded, 0);
    EXPECT_EQ(cached.last_report().sweeps, 0);
    HarmonicPlanner fresh(field, whole_grid());
    const PlanResult once = fresh.plan(q);
    EXPECT_GT(once.stats.expanded, 0);
    EXPECT_EQ(once.waypoints, again.waypoints);
  }
  // Another radius is another solution.
  const PlanRequest wider = request(first.start, first.goal, 0.01);
  const PlanResult rw = cached.plan(wider);
  if (rw.status == PlanStatus::kOk) {
    EXPECT_FALSE(cached.last_report().cached);
  }
}

TEST(Harmonic, ExpansionBudgetStopsTheSolve) {
  const map::VoxelGrid grid(Index3(30, 30, 10), 0.25, Eigen::Vector3d::Zero(),
                            map::VoxelState::kFree);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  HarmonicPlanner planner(field);
  PlanRequest q = request({0.5, 0.5, 1.25}, {6.5, 6.5, 1.25}, 0.0);
  q.budget.max_expansions = 5000;
  PlanResult r = planner.plan(q);
  EXPECT_EQ(r.status, PlanStatus::kBudgetExhausted);
  EXPECT_NE(r.reason.find("expansion budget of 5000 voxel updates"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("before the potential converged"), std::string::npos) << r.reason;
  EXPECT_TRUE(r.waypoints.empty());
  EXPECT_LE(r.stats.expanded, 5000);
  // A failed solve is not cached: the same query with room converges and succeeds.
  q.budget.max_expansions = std::numeric_limits<std::int64_t>::max();
  r = planner.plan(q);
  test::expect_any_angle_verified(field, q, r);
  EXPECT_FALSE(planner.last_report().cached);
}

// --budget-ms: an open 60³ cube needs thousands of sweeps of 216,000 voxels, far more than 20 ms
// (the outcome, not the time, is asserted): budget_exhausted, with a reason naming the budget.
TEST(Harmonic, TimeBudgetStopsTheSolveWithAReason) {
  const map::VoxelGrid grid(Index3(60, 60, 60), 0.25, Eigen::Vector3d::Zero(),
                            map::VoxelState::kFree);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  HarmonicPlanner planner(field, whole_grid());
  PlanRequest q = request({0.2, 0.2, 0.2}, {14.8, 14.8, 14.8}, 0.0);
  q.budget.max_expansions = 10;  // the traversability is built (and kept) before this stops
  ASSERT_EQ(planner.plan(q).status, PlanStatus::kBudgetExhausted);
  q.budget.max_expansions = std::numeric_limits<std::int64_t>::max();
  q.budget.time_ms = 20.0;
  const PlanResult r = planner.plan(q);
  EXPECT_EQ(r.status, PlanStatus::kBudgetExhausted);
  EXPECT_TRUE(r.waypoints.empty());
  EXPECT_NE(r.reason.find("time budget of 20 ms"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("before the potential converged"), std::string::npos) << r.reason;
  EXPECT_LT(planner.psi(grid.index_of(q.goal), 0.0, grid.index_of(q.goal)), 0.0);  // not cached
}

TEST(Harmonic, WindowMemoryLimit) {
  const map::VoxelGrid grid(Index3(30, 30, 10), 0.25, Eigen::Vector3d::Zero(),
                            map::VoxelState::kFree);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  HarmonicSettings settings;
  settings.max_window_mb = 0.01;
  HarmonicPlanner planner(field, settings);
  const PlanResult r = planner.plan(request({0.5, 0.5, 1.25}, {6.5, 6.5, 1.25}, 0.0));
  EXPECT_EQ(r.status, PlanStatus::kBudgetExhausted);
  EXPECT_NE(r.reason.find("over the limit of 0.01 MB"), std::string::npos) << r.reason;
  settings.max_window_mb = -1.0;
  EXPECT_THROW(HarmonicPlanner(field, settings), Error);
}

TEST(Harmonic, SameAnswerWithOneThreadOrAll) {
  const map::VoxelGrid grid = test::random_grid(Index3(40, 36, 20), 0.1, 0.0, 17, 0.25);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  GridSearch astar(field);
  const auto pairs = test::connected_pairs(field, astar, 0.0, 2, 5, 4.0);
  ASSERT_EQ(pairs.size(), 2U);
  for (const auto& [s, t] : pairs) {
    const PlanRequest q = request(grid.centre(s), grid.centre(t), 0.0);
    HarmonicPlanner parallel(field);
    const PlanResult all = parallel.plan(q);
    PlanResult one;
    {
      const tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
      HarmonicPlanner serial(field);
      one = serial.plan(q);
    }
    test::expect_any_angle_verified(field, q, all);
    EXPECT_EQ(one.waypoints, all.waypoints);
    EXPECT_EQ(one.stats.expanded, all.stats.expanded);
  }
}

TEST(Harmonic, MovingAiScenariosAtRadiusZero) {
  const auto path = test::shared_data("movingai3d/Simple.3dmap.3dscen");
  MAVNAV_REQUIRE_SHARED(path);
  const ScenarioFile file = load_movingai_scenarios(path);
  const map::LoadedMap loaded = map::load_map(file.map_path);
  const map::DistanceField field(loaded.grid, map::UnknownPolicy::kOccupied);
  HarmonicPlanner planner(field);
  // The scenario file runs from short to long queries: a bounded sample from its first half.
  const std::size_t count = test::sanitized() ? 2 : 8;
  for (const std::size_t i : test::evenly_spread(file.scenarios.size() / 2, count)) {
    const Scenario& s = file.scenarios[i];
    const PlanRequest q = request(s.start, s.goal, 0.0);
    const PlanResult r = planner.plan(q);
    SCOPED_TRACE("scenario " + std::to_string(i));
    test::expect_any_angle_verified(field, q, r);
    // The published optimum is a grid optimum: the grid ascent cannot beat it, a streamline can.
    if (!planner.last_report().streamline) {
      EXPECT_GE(r.length_m + 1e-6, s.optimal_length);
    }
  }
}

// Random connected queries at most 6 m apart (the solve's window, hence its cost, grows with the
// distance: see docs/benchmarks.md).
TEST(Harmonic, PowerPlantRandomQueries) {
  const map::LoadedMap loaded = map::load_map(test::bundled_power_plant_map());
  const map::VoxelGrid& grid = loaded.grid;
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  HarmonicPlanner planner(field);
  GridSearch astar(field);
  const double r = 0.5;
  const Traversability& trav = astar.traversability(r);
  const int wanted = test::sanitized() ? 1 : 3;
  SplitMix64 rng(2015);
  int done = 0;
  for (int draw = 0; draw < 100000 && done < wanted; ++draw) {
    const Index3 s(rng.integer(0, grid.size().x() - 1), rng.integer(0, grid.size().y() - 1),
                   rng.integer(0, grid.size().z() - 1));
    const Index3 t = s + Index3(rng.integer(-16, 16), rng.integer(-16, 16), rng.integer(-16, 16));
    if (!grid.contains(t) || (t - s).norm() < 8.0) continue;
    const std::int32_t c = trav.component[astar.padded_index(s)];
    if (c == 0 || trav.component[astar.padded_index(t)] != c) continue;
    const PlanRequest q = request(grid.centre(s), grid.centre(t), r);
    const PlanResult a = astar.plan(q);
    ASSERT_EQ(a.status, PlanStatus::kOk) << a.reason;
    const PlanResult h = planner.plan(q);
    test::expect_any_angle_verified(field, q, h);
    if (!planner.last_report().streamline) {
      EXPECT_GE(h.length_m + 1e-9, a.length_m);
    }
    ++done;
  }
  EXPECT_EQ(done, wanted);
}

}  // namespace
}  // namespace mavnav::plan
