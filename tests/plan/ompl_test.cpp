// The OMPL sampling planners (ompl_planners.hpp): verified paths, statuses, seeding, parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "mavnav/core/error.hpp"
#include "mavnav/map/distance_field.hpp"
#include "mavnav/map/generate.hpp"
#include "mavnav/path/simplify.hpp"
#include "mavnav/plan/planner.hpp"

#ifdef MAVNAV_HAVE_OMPL
#include "mavnav/plan/ompl_planners.hpp"
#include "test_support.hpp"
#endif

namespace mavnav::plan {
namespace {

using map::Index3;

#ifndef MAVNAV_HAVE_OMPL

// Built with -DMAVNAV_WITH_OMPL=OFF: the registry must not offer what it cannot make.
TEST(Ompl, AbsentWithoutOmpl) {
  const map::VoxelGrid grid(Index3(4, 4, 4), 1.0, Eigen::Vector3d::Zero(), map::VoxelState::kFree);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  for (const std::string& name : planner_names())
    EXPECT_EQ(name.rfind("ompl-", 0), std::string::npos);
  EXPECT_EQ(make_planner("ompl-rrtconnect", field), nullptr);
}

#else

const std::vector<std::string> kPlanners = {"ompl-rrtconnect", "ompl-rrtstar",
                                            "ompl-informedrrtstar", "ompl-bitstar"};

// 10 × 10 × 3 m, 0.25 m voxels, a wall across x ∈ [4.75, 5.25) with one gap y ∈ [7.5, 9) m
// (`gap` = false: no gap). Outside the grid counts as occupied.
map::VoxelGrid wall_map(bool gap) {
  map::VoxelGrid grid(Index3(40, 40, 12), 0.25, Eigen::Vector3d::Zero(), map::VoxelState::kFree);
  for (int z = 0; z < 12; ++z) {
    for (int y = 0; y < 40; ++y) {
      if (gap && y >= 30 && y < 36) continue;
      for (int x = 19; x < 21; ++x) grid.set_state(Index3(x, y, z), map::VoxelState::kOccupied);
    }
  }
  return grid;
}

constexpr double kRadius = 0.3;
const Eigen::Vector3d kStart(2.0, 2.0, 1.5);
const Eigen::Vector3d kGoal(8.0, 2.0, 1.5);

PlanRequest sampler_request(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                            std::int64_t samples, std::uint64_t seed = 1) {
  PlanRequest q;
  q.start = start;
  q.goal = goal;
  q.radius_m = kRadius;
  q.seed = seed;
  q.budget.time_ms = std::numeric_limits<double>::infinity();  // the sample budget decides
  q.budget.max_expansions = samples;
  return q;
}

// The exact clearance of p: the distance to the nearest blocked voxel cube or to the outside of
// the grid (blocked under UnknownPolicy::kOccupied), by brute force over every voxel.
double true_clearance(const map::VoxelGrid& grid, const Eigen::Vector3d& p) {
  const Eigen::Vector3d lo = grid.bounds_min();
  const Eigen::Vector3d hi = grid.bounds_max();
  double best = std::min((p - lo).minCoeff(), (hi - p).minCoeff());
  const double res = grid.resolution();
  for (int z = 0; z < grid.size().z(); ++z) {
    for (int y = 0; y < grid.size().y(); ++y) {
      for (int x = 0; x < grid.size().x(); ++x) {
        const Index3 v(x, y, z);
        if (grid.state(v) == map::VoxelState::kFree) continue;
        const Eigen::Vector3d cube_lo = lo + v.cast<double>() * res;
        const Eigen::Vector3d gap =
            (cube_lo - p).cwiseMax(p - (cube_lo.array() + res).matrix()).cwiseMax(0.0);
        best = std::min(best, gap.norm());
      }
    }
  }
  return best;
}

// Independent of the planner: the library's verifier, exact endpoints, a reported length equal
// to the polyline's, and the exact clearance (brute force) ≥ r at dense samples of every segment.
void expect_sampler_path_verified(const map::DistanceField& field, const PlanRequest& q,
                                  const PlanResult& r) {
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.reason;
  ASSERT_GE(r.waypoints.size(), 2U);
  EXPECT_EQ(r.waypoints.front(), q.start);
  EXPECT_EQ(r.waypoints.back(), q.goal);
  EXPECT_EQ(path::verify(r.waypoints, q.start, q.goal, field, q.radius_m), "");
  EXPECT_NEAR(r.length_m, path_length(r.waypoints), 1e-9);
  EXPECT_GE(r.min_clearance_m + 1e-9, q.radius_m);
  const double step = field.grid().resolution() / (test::sanitized() ? 1.0 : 4.0);
  for (std::size_t i = 1; i < r.waypoints.size(); ++i) {
    const Eigen::Vector3d a = r.waypoints[i - 1];
    const Eigen::Vector3d b = r.waypoints[i];
    const int n = std::max(1, static_cast<int>((b - a).norm() / step));
    for (int s = 0; s <= n; ++s) {
      const Eigen::Vector3d p = a + (b - a) * (double(s) / n);
      ASSERT_GE(true_clearance(field.grid(), p) + 1e-9, q.radius_m)
          << "segment " << i << " at " << p.transpose();
    }
  }
}

// Every path from kStart to kGoal crosses the plane x = 5 inside the gap's clear part, y ∈ [7.8,
// 8.7], z ∈ [0.3, 2.7] (clearance ≥ 0.3 from the wall edges and the box), so it is at least
// min over that window of |start − p| + |p − goal| = 2·√(3² + 5.8²) (at y = 7.8, z = 1.5).
const double kShortestThroughGap = 2.0 * std::sqrt(9.0 + 5.8 * 5.8);

TEST(Ompl, RegisteredByName) {
  const map::VoxelGrid grid = wall_map(true);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  const std::vector<std::string> names = planner_names();
  for (const std::string& name : kPlanners) {
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
    const auto planner = make_planner(name, field);
    ASSERT_NE(planner, nullptr) << name;
    EXPECT_EQ(planner->name(), name);
  }
}

TEST(Ompl, EachPlannerReturnsAVerifiedPathThroughTheGap) {
  const map::VoxelGrid grid = wall_map(true);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  for (const std::string& name : kPlanners) {
    SCOPED_TRACE(name);
    const auto planner = make_planner(name, field);
    const PlanRequest q = sampler_request(kStart, kGoal, 3000);
    const PlanResult r = planner->plan(q);
    expect_sampler_path_verified(field, q, r);
    EXPECT_GE(r.length_m, kShortestThroughGap - 1e-9);
    // Loose: sampling paths are not optimal, but a detour of half again is a broken planner.
    EXPECT_LE(r.length_m, 1.5 * kShortestThroughGap);
    EXPECT_GT(r.stats.expanded, 0);
    // BIT* finishes its batch: 100 valid samples, at most 2 draws each (OMPL's default).
    EXPECT_LE(r.stats.expanded, 3000 + 200);
  }
}

TEST(Ompl, ForestMapPathsAreVerified) {
  map::GenerateOptions options;
  options.kind = map::MapKind::kForest;
  options.seed = 7;
  options.resolution = 1.0;  // 50 × 50 × 20 voxels: coarse, quick
  const map::VoxelGrid grid = map::generate_map(options);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  PlanRequest q =
      sampler_request({3.5, 3.5, 4.5}, {46.5, 45.5, 6.5}, test::sanitized() ? 1000 : 3000);
  q.radius_m = 0.5;
  for (const std::string& name : kPlanners) {
    SCOPED_TRACE(name);
    const PlanResult r = make_planner(name, field)->plan(q);
    expect_sampler_path_verified(field, q, r);
    EXPECT_GE(r.length_m + 1e-9, (q.goal - q.start).norm());
  }
}

TEST(Ompl, ClearStraightLineNeedsNoSampling) {
  const map::VoxelGrid grid = wall_map(true);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  const PlanRequest q = sampler_request({1.0, 1.0, 1.0}, {4.0, 6.0, 2.0}, 1000);
  for (const std::string& name : kPlanners) {
    const PlanResult r = make_planner(name, field)->plan(q);
    expect_sampler_path_verified(field, q, r);
    EXPECT_EQ(r.waypoints.size(), 2U) << name;
    EXPECT_EQ(r.stats.expanded, 0) << name;
  }
}

TEST(Ompl, WalledOffGoalIsNoPathWithoutSampling) {
  const map::VoxelGrid grid = wall_map(false);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  for (const std::string& name : kPlanners) {
    const PlanResult r = make_planner(name, field)->plan(sampler_request(kStart, kGoal, 1'000'000));
    EXPECT_EQ(r.status, PlanStatus::kNoPath) << name;
    EXPECT_NE(r.reason.find("connected"), std::string::npos) << r.reason;
    EXPECT_EQ(r.stats.expanded, 0) << name;
    EXPECT_TRUE(r.waypoints.empty());
  }
}

TEST(Ompl, InvalidQueriesAreRejectedLikeTheGridPlanners) {
  const map::VoxelGrid grid = wall_map(true);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  const auto planner = make_planner("ompl-rrtstar", field);
  const Eigen::Vector3d in_wall(5.0, 2.0, 1.5);
  PlanResult r = planner->plan(sampler_request(in_wall, kGoal, 1000));
  EXPECT_EQ(r.status, PlanStatus::kInvalidQuery);
  EXPECT_EQ(r.reason.rfind("start", 0), 0U) << r.reason;
  r = planner->plan(sampler_request(kStart, in_wall, 1000));
  EXPECT_EQ(r.status, PlanStatus::kInvalidQuery);
  EXPECT_EQ(r.reason.rfind("goal", 0), 0U) << r.reason;
  r = planner->plan(sampler_request(kStart, {20.0, 2.0, 1.5}, 1000));
  EXPECT_EQ(r.status, PlanStatus::kInvalidQuery);
  EXPECT_NE(r.reason.find("outside the map"), std::string::npos) << r.reason;
  r = planner->plan(sampler_request({std::nan(""), 1.0, 1.0}, kGoal, 1000));
  EXPECT_EQ(r.status, PlanStatus::kInvalidQuery);
  PlanRequest wrong_policy = sampler_request(kStart, kGoal, 1000);
  wrong_policy.unknown = map::UnknownPolicy::kFree;
  EXPECT_EQ(planner->plan(wrong_policy).status, PlanStatus::kInvalidQuery);
}

TEST(Ompl, SnappedStartStillBeginsAtTheGivenPoint) {
  const map::VoxelGrid grid = wall_map(true);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  // 0.1 m from the wall face (x = 4.75): too close for r = 0.3, within 0.6 m of clear centres.
  PlanRequest q = sampler_request({4.65, 2.0, 1.5}, kGoal, 3000);
  EXPECT_EQ(make_planner("ompl-rrtconnect", field)->plan(q).status, PlanStatus::kInvalidQuery);
  q.snap_distance_m = 0.6;
  const PlanResult r = make_planner("ompl-rrtconnect", field)->plan(q);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.reason;
  EXPECT_EQ(r.waypoints.front(), q.start);
  EXPECT_EQ(r.waypoints.back(), q.goal);
  // Everything after the snap jump keeps the radius.
  const std::vector<Eigen::Vector3d> rest(r.waypoints.begin() + 1, r.waypoints.end());
  EXPECT_EQ(path::verify(rest, rest.front(), q.goal, field, q.radius_m), "");
}

TEST(Ompl, BudgetEndsTheSearchWithoutASolution) {
  const map::VoxelGrid grid = wall_map(true);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  for (const std::string& name : kPlanners) {
    PlanResult r = make_planner(name, field)->plan(sampler_request(kStart, kGoal, 0));
    EXPECT_EQ(r.status, PlanStatus::kBudgetExhausted) << name;
    EXPECT_NE(r.reason.find("sample budget"), std::string::npos) << r.reason;
    PlanRequest q = sampler_request(kStart, kGoal, 1'000'000);
    q.budget.time_ms = 0.0;
    r = make_planner(name, field)->plan(q);
    EXPECT_EQ(r.status, PlanStatus::kBudgetExhausted) << name;
    EXPECT_NE(r.reason.find("time budget"), std::string::npos) << r.reason;
  }
}

// Same seed and sample budget → bit-identical waypoints, whether the query repeats on the same
// object, runs on a fresh one or runs in two threads at once; another seed → another path.
TEST(Ompl, SeededRunsRepeatExactly) {
  const map::VoxelGrid grid = wall_map(true);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  const std::int64_t samples = test::sanitized() ? 400 : 1500;
  for (const std::string& name : kPlanners) {
    SCOPED_TRACE(name);
    const auto planner = make_planner(name, field);
    const PlanResult first = planner->plan(sampler_request(kStart, kGoal, samples, 42));
    ASSERT_EQ(first.status, PlanStatus::kOk) << first.reason;
    const PlanResult again = planner->plan(sampler_request(kStart, kGoal, samples, 42));
    EXPECT_EQ(again.waypoints, first.waypoints);
    EXPECT_EQ(again.stats.expanded, first.stats.expanded);
    PlanResult in_thread[2];
    std::thread a([&] {
      in_thread[0] = make_planner(name, field)->plan(sampler_request(kStart, kGoal, samples, 42));
    });
    std::thread b([&] {
      in_thread[1] = make_planner(name, field)->plan(sampler_request(kStart, kGoal, samples, 42));
    });
    a.join();
    b.join();
    EXPECT_EQ(in_thread[0].waypoints, first.waypoints);
    EXPECT_EQ(in_thread[1].waypoints, first.waypoints);
    const PlanResult other = planner->plan(sampler_request(kStart, kGoal, samples, 43));
    ASSERT_EQ(other.status, PlanStatus::kOk) << other.reason;
    EXPECT_NE(other.waypoints, first.waypoints);
  }
}

TEST(Ompl, ParametersAreCheckedByName) {
  const map::VoxelGrid grid = wall_map(true);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  EXPECT_NE(make_planner("ompl-rrtconnect", field, {{"range_m", 2.0}, {"simplify_ms", 50.0}}),
            nullptr);
  EXPECT_NE(make_planner("ompl-rrtstar", field, {{"goal_bias", 0.1}, {"rewire_factor", 1.5}}),
            nullptr);
  EXPECT_NE(make_planner("ompl-bitstar", field, {{"samples_per_batch", 50.0}}), nullptr);
  try {
    (void)make_planner("ompl-rrtconnect", field, {{"goal_bias", 0.1}});
    ADD_FAILURE() << "rrtconnect accepted goal_bias";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kBadInput);
    EXPECT_NE(std::string(e.what()).find("goal_bias"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)make_planner("ompl-bitstar", field, {{"range_m", 1.0}}), Error);
  EXPECT_THROW((void)make_planner("ompl-rrtstar", field, {{"goal_bias", 2.0}}), Error);
  EXPECT_THROW((void)make_planner("ompl-bitstar", field, {{"samples_per_batch", 0.5}}), Error);
  // A shorter range is a real setting: RRT-Connect then needs more samples for the same query.
  const PlanResult wide =
      make_planner("ompl-rrtconnect", field)->plan(sampler_request(kStart, kGoal, 100'000));
  const PlanResult narrow = make_planner("ompl-rrtconnect", field, {{"range_m", 0.2}})
                                ->plan(sampler_request(kStart, kGoal, 100'000));
  ASSERT_EQ(wide.status, PlanStatus::kOk) << wide.reason;
  ASSERT_EQ(narrow.status, PlanStatus::kOk) << narrow.reason;
  EXPECT_GT(narrow.stats.expanded, wide.stats.expanded);
}

#endif  // MAVNAV_HAVE_OMPL

}  // namespace
}  // namespace mavnav::plan
