// pipeline::plan_route, the composition every front end calls: its answers keep the radius by an
// independent brute-force clearance, a kept planner answers as a fresh one does, bad options are
// refused by name, and the JSON carries the fields `mavnav plan --json` documents.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "mavnav/core/error.hpp"
#include "mavnav/core/random.hpp"
#include "mavnav/map/distance_field.hpp"
#include "mavnav/path/simplify.hpp"
#include "mavnav/pipeline/route.hpp"
#include "mavnav/plan/planner.hpp"
#include "test_support.hpp"

namespace mavnav::pipeline {
namespace {

// A 10×6×5 m box with a wall x ∈ [4, 4.5) that leaves a gap only above z = 3 m.
map::VoxelGrid walled_box() {
  map::VoxelGrid grid(map::Index3(40, 24, 20), 0.25, Eigen::Vector3d::Zero(),
                      map::VoxelState::kFree);
  for (int x = 0; x < 40; ++x) {
    for (int y = 0; y < 24; ++y) {
      for (int z = 0; z < 20; ++z) {
        const Eigen::Vector3d c = grid.centre(map::Index3(x, y, z));
        if (c.x() > 4.0 && c.x() < 4.5 && c.z() < 3.0) {
          grid.set_state(map::Index3(x, y, z), map::VoxelState::kOccupied);
        }
      }
    }
  }
  return grid;
}

// Distance from `p` to the nearest occupied voxel cube, by visiting every voxel.
double brute_force_clearance(const map::VoxelGrid& grid, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  const double h = grid.resolution() / 2.0;
  for (int x = 0; x < grid.size().x(); ++x) {
    for (int y = 0; y < grid.size().y(); ++y) {
      for (int z = 0; z < grid.size().z(); ++z) {
        if (grid.state(map::Index3(x, y, z)) != map::VoxelState::kOccupied) continue;
        const Eigen::Vector3d c = grid.centre(map::Index3(x, y, z));
        const Eigen::Vector3d d = ((p - c).cwiseAbs().array() - h).cwiseMax(0.0).matrix();
        best = std::min(best, d.norm());
      }
    }
  }
  return best;
}

TEST(Route, TrajectoryRouteKeepsTheRadiusEverywhere) {
  const map::VoxelGrid grid = walled_box();
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  RouteOptions options;
  options.radius_m = 0.5;
  options.trajectory = true;
  const Eigen::Vector3d start(1, 3, 1);
  const Eigen::Vector3d goal(8, 3, 1);
  const Route route = plan_route(field, start, goal, options);
  ASSERT_TRUE(route.ok()) << route.plan.reason;
  ASSERT_GE(route.plan.waypoints.size(), 3u);  // the wall forces a climb
  EXPECT_EQ(route.plan.waypoints.front(), start);
  EXPECT_EQ(route.plan.waypoints.back(), goal);
  for (std::size_t i = 1; i < route.plan.waypoints.size(); ++i) {
    const Eigen::Vector3d a = route.plan.waypoints[i - 1];
    const Eigen::Vector3d b = route.plan.waypoints[i];
    for (int k = 0; k <= 50; ++k) {
      const Eigen::Vector3d p = a + (b - a) * (k / 50.0);
      EXPECT_GE(brute_force_clearance(grid, p), options.radius_m - 1e-9) << p.transpose();
    }
  }
  ASSERT_TRUE(route.trajectory.has_value());
  EXPECT_TRUE(route.trajectory->ok()) << route.trajectory->reason;
  EXPECT_GE(route.trajectory->metrics.min_clearance_m, options.radius_m - 1e-9);
  ASSERT_TRUE(route.path.has_value());
  EXPECT_GE(route.path->raw_length_m,
            route.plan.length_m - 1e-9);  // post-processing never lengthens
}

TEST(Route, AKeptPlannerAnswersAsAFreshOne) {
  const map::VoxelGrid grid = walled_box();
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  RouteOptions options;
  options.planner = "jps";
  const auto planner = plan::make_planner(options.planner, field, options.params);
  ASSERT_NE(planner, nullptr);
  for (const Eigen::Vector3d& goal : {Eigen::Vector3d(8, 3, 1), Eigen::Vector3d(8, 5, 4)}) {
    const Route fresh = plan_route(field, {1, 3, 1}, goal, options);
    const Route kept = plan_route(*planner, field, {1, 3, 1}, goal, options);
    ASSERT_TRUE(fresh.ok());
    EXPECT_EQ(kept.plan.waypoints, fresh.plan.waypoints);
    EXPECT_EQ(kept.plan.length_m, fresh.plan.length_m);
  }
}

TEST(Route, BadOptionsAreRefusedByName) {
  const map::VoxelGrid grid = walled_box();
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  const auto refused = [&](RouteOptions options, const std::string& name) {
    try {
      (void)plan_route(field, {1, 3, 1}, {8, 3, 1}, options);
      ADD_FAILURE() << "accepted bad " << name;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kBadInput);
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  RouteOptions o;
  o.planner = "hyperdrive";
  refused(o, "planner");
  o = {};
  o.radius_m = std::nan("");
  refused(o, "radius");
  o = {};
  o.push_away_m = 0.4;  // not above the 0.5 m radius
  refused(o, "push-away");
  o = {};
  o.budget_ms = 0.0;
  refused(o, "budget-ms");
  o = {};
  o.max_speed_m_s = -1.0;
  refused(o, "vmax");
}

TEST(Route, JsonHasThePlanDocumentsFields) {
  const map::VoxelGrid grid = walled_box();
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  RouteOptions options;
  const Route ok = plan_route(field, {1, 3, 1}, {8, 3, 1}, options);
  const nlohmann::json j = to_json(ok);
  EXPECT_EQ(j.at("status"), "ok");
  EXPECT_EQ(j.at("planner"), "astar");
  EXPECT_EQ(j.at("waypoints").size(), ok.plan.waypoints.size());
  EXPECT_EQ(j.at("path").at("simplify"), "taut");  // the default
  EXPECT_FALSE(j.contains("reason"));
  EXPECT_FALSE(j.contains("trajectory"));
  // A goal inside the wall: not ok, a reason, no path report.
  const Route blocked = plan_route(field, {1, 3, 1}, {4.25, 3, 1}, options);
  EXPECT_NE(blocked.plan.status, plan::PlanStatus::kOk);
  const nlohmann::json b = to_json(blocked);
  EXPECT_FALSE(b.at("reason").get<std::string>().empty());
  EXPECT_FALSE(b.contains("path"));
}

// The default route refines the A* path and theta's, and reports the shorter: on random maps it
// is never longer than A* + shortcut nor than theta's own path (both computed here, apart from
// the route), keeps the radius by verify, and names the seed it took.
TEST(Route, DefaultIsNoLongerThanAStarShortcutOrTheta) {
  int checked = 0;
  int from_theta = 0;
  for (int seed = 1; seed <= 4; ++seed) {
    const map::VoxelGrid grid = test::random_grid(map::Index3(20, 20, 8), 0.15, 0.0,
                                                  static_cast<std::uint64_t>(seed), 0.25);
    const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
    auto astar = plan::make_planner("astar", field);
    auto theta = plan::make_planner("theta", field);
    RefinePlanners kept(field);
    SplitMix64 rng(static_cast<std::uint64_t>(40 + seed));
    const Eigen::Vector3d lo = grid.bounds_min();
    const Eigen::Vector3d hi = grid.bounds_max();
    for (int q = 0; q < 8; ++q) {
      RouteOptions options;
      options.radius_m = q % 2 == 0 ? 0.0 : 0.3;
      const auto free_point = [&] {
        Eigen::Vector3d p;
        do {
          p = {rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()),
               rng.uniform(lo.z(), hi.z())};
        } while (field.clearance(p) <= options.radius_m + 0.05);
        return p;
      };
      const Eigen::Vector3d start = free_point();
      const Eigen::Vector3d goal = free_point();
      plan::PlanRequest request;
      request.start = start;
      request.goal = goal;
      request.radius_m = options.radius_m;
      const plan::PlanResult a = astar->plan(request);
      const plan::PlanResult t = theta->plan(request);
      const Route route = plan_route(*astar, field, start, goal, options, &kept);
      if (a.status != plan::PlanStatus::kOk) {
        EXPECT_FALSE(route.ok()) << "seeds refine an answer, they do not replace a failed one";
        continue;
      }
      ASSERT_TRUE(route.ok()) << route.plan.reason;
      ASSERT_TRUE(route.path.has_value());
      const double length = plan::path_length(route.plan.waypoints);
      const double shortcut_length =
          plan::path_length(path::shortcut(a.waypoints, field, options.radius_m));
      EXPECT_LE(length, shortcut_length + 1e-9) << "map " << seed << " query " << q;
      if (t.status == plan::PlanStatus::kOk) {
        EXPECT_LE(length, plan::path_length(t.waypoints) + 1e-9)
            << "map " << seed << " query " << q;
      }
      EXPECT_EQ(path::verify(route.plan.waypoints, start, goal, field, options.radius_m), "");
      // theta is skipped only when the start sees the goal (the straight segment is the route).
      const bool straight = field.segment_clear(start, goal, options.radius_m);
      ASSERT_EQ(route.path->seeds.size(), straight ? 1U : 2U);
      EXPECT_EQ(route.path->seeds[0].planner, "astar");
      if (straight) {
        EXPECT_EQ(route.plan.waypoints.size(), 2U);
      } else {
        EXPECT_EQ(route.path->seeds[1].planner, "theta");
      }
      EXPECT_TRUE(route.path->refined_from == "astar" || route.path->refined_from == "theta");
      from_theta += route.path->refined_from == "theta" ? 1 : 0;
      // The same query again (fresh refine planners) gives the same route.
      EXPECT_EQ(plan_route(*astar, field, start, goal, options).plan.waypoints,
                route.plan.waypoints);
      ++checked;
    }
  }
  EXPECT_GT(checked, 16);
  std::printf("default route: %d queries, %d refined from theta's path\n", checked, from_theta);
}

TEST(Route, AlsoRefineCanBeSwitchedOffAndNamesUnknownPlanners) {
  const map::VoxelGrid grid = walled_box();
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  RouteOptions options;
  options.also_refine.clear();
  const Route alone = plan_route(field, {1, 3, 1}, {8, 3, 1}, options);
  ASSERT_TRUE(alone.ok());
  ASSERT_EQ(alone.path->seeds.size(), 1U);
  EXPECT_EQ(alone.path->refined_from, "astar");
  EXPECT_EQ(to_json(alone)["path"]["refined_from"], "astar");
  options.also_refine = {"no-such-planner"};
  try {
    (void)plan_route(field, {1, 3, 1}, {8, 3, 1}, options);
    ADD_FAILURE() << "an unknown also-refine planner was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kBadInput);
    EXPECT_NE(std::string(e.what()).find("also-refine"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mavnav::pipeline
