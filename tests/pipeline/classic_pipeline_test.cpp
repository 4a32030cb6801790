// The `classic` pipeline (the seed report's flight): its legs and a whole empty-world task, and
// the controller each pipeline's flights get (`classic` and `straight` the default gains: the
// baseline must fly as before).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "mavnav/core/error.hpp"

#include "mavnav/map/distance_field.hpp"
#include "mavnav/pipeline/flight.hpp"
#include "mavnav/pipeline/pipelines.hpp"
#include "mavnav/sim/mission.hpp"
#include "test_support.hpp"

namespace mavnav::pipeline {
namespace {

TEST(ClassicPipeline, EmptyWorldLegIsTheGoalAlone) {
  // §3.2.5: with nothing in the way the start–goal ray replaces the path by the goal itself.
  const sim::Mission m = sim::make_task("t4.1");
  const map::VoxelGrid grid = empty_world(m);
  const map::DistanceField field(grid, map::UnknownPolicy::kFree);
  ClassicPipeline classic(field);
  const auto leg = classic.plan_leg({0, 0, 1}, {20, 0, 9}, 30.0);
  ASSERT_TRUE(leg.has_value()) << classic.last_outcome();
  EXPECT_EQ(leg->mode, sim::Leg::Mode::kWaypoints);
  ASSERT_EQ(leg->waypoints.size(), 1u);
  EXPECT_EQ(leg->waypoints[0], Eigen::Vector3d(20, 0, 9));
}

TEST(ClassicPipeline, DetoursAroundAWallNodeByNode) {
  // A wall x ∈ [4, 4.5), y < 3 across a 12×10×6 m box: the ray is blocked, the greedy walk goes
  // around its end at y = 3 and every inner node keeps the fixed 2-voxel block: with the 5×5×5
  // block around its voxel free, the nearest blocked cube starts 3 voxels away, 2.5 voxels
  // (0.625 m) from the node's centre — checked by brute force over every blocked voxel.
  map::VoxelGrid grid(map::Index3(48, 40, 24), 0.25, Eigen::Vector3d(-4, -5, 0),
                      map::VoxelState::kFree);
  for (int x = 0; x < 48; ++x) {
    for (int y = 0; y < 40; ++y) {
      grid.set_state(map::Index3(x, y, 0), map::VoxelState::kOccupied);
      for (int z = 0; z < 24; ++z) {
        const Eigen::Vector3d c = grid.centre(map::Index3(x, y, z));
        if (c.x() > 4.0 && c.x() < 4.5 && c.y() < 3.0) {
          grid.set_state(map::Index3(x, y, z), map::VoxelState::kOccupied);
        }
      }
    }
  }
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  ClassicPipeline classic(field);
  const auto leg = classic.plan_leg({0, 0, 2}, {7, 0, 2}, 0.0);
  ASSERT_TRUE(leg.has_value()) << classic.last_outcome();
  EXPECT_EQ(leg->mode, sim::Leg::Mode::kWaypoints);
  ASSERT_GE(leg->waypoints.size(), 2u);
  EXPECT_LT((leg->waypoints.back() - Eigen::Vector3d(7, 0, 2)).norm(), 1e-9);
  const auto exact_clearance = [&](const Eigen::Vector3d& p) {
    double best = 1e9;
    for (int x = 0; x < grid.size().x(); ++x) {
      for (int y = 0; y < grid.size().y(); ++y) {
        for (int z = 0; z < grid.size().z(); ++z) {
          const map::Index3 v(x, y, z);
          if (grid.state(v) != map::VoxelState::kOccupied) continue;
          const Eigen::Vector3d lo = grid.origin() + v.cast<double>() * 0.25;
          const Eigen::Vector3d hi = lo + Eigen::Vector3d::Constant(0.25);
          best = std::min(best, (p.cwiseMax(lo).cwiseMin(hi) - p).norm());
        }
      }
    }
    return best;
  };
  double max_y = -1e9;
  for (std::size_t i = 0; i + 1 < leg->waypoints.size(); ++i) {
    max_y = std::max(max_y, leg->waypoints[i].y());
    EXPECT_GE(exact_clearance(leg->waypoints[i]), 0.625 - 1e-9) << i;
  }
  EXPECT_GT(max_y, 3.0);  // it went round the end of the wall
}

TEST(ClassicPipeline, FliesT41WaypointByWaypointAndSettles) {
  sim::Mission m = sim::make_task("t4.1");
  if (test::sanitized()) {
    // Under ASan/UBSan: the first two legs, shortened (the behaviour is the same per leg).
    std::cout << "MAVNAV_SANITIZED: flying the first two t4.1 legs only\n";
    m.waypoints.resize(2);
  }
  m.settle_s = 5.0;
  for (auto& w : m.waypoints) w.duration_s = 20.0;
  const MissionWorld world(m, ".");
  FlightOptions options;
  options.pipeline = "classic";
  options.seed = 3;
  const Flight flight = fly(m, world, options);
  const sim::MissionResult& r = flight.result;
  EXPECT_FALSE(r.collided);
  ASSERT_EQ(r.score.waypoints.size(), m.waypoints.size());
  for (const auto& w : r.score.waypoints) {
    EXPECT_TRUE(w.settled) << w.position.transpose();
    EXPECT_LT(w.position_rms_m, 0.05);
  }
  for (const auto& l : r.legs) {
    EXPECT_TRUE(l.planned);
    // Publication → settled is part of the leg: its energy is positive and at most the leg's.
    EXPECT_GT(l.transit_energy_j, 0.0);
    EXPECT_LE(l.transit_energy_j, l.energy_j);
    EXPECT_EQ(l.collisions, 0);
  }
  // The log's setpoint jumps straight to each waypoint the instant it is published (a
  // single-node leg): the report's position steps, not a trajectory.
  bool found = false;
  for (std::size_t i = 1; i < r.log.size() && !found; ++i) {
    if (r.log[i].waypoint == 1 && r.log[i - 1].waypoint == 0) {
      EXPECT_LT((r.log[i].setpoint_position - m.waypoints[1].position).norm(), 1e-9);
      found = true;
    }
  }
  EXPECT_TRUE(found);
}

TEST(Flight, UnknownPipelineIsBadInput) {
  const sim::Mission m = sim::make_task("t4.1");
  const MissionWorld world(m, ".");
  FlightOptions options;
  options.pipeline = "magic";
  EXPECT_THROW(fly(m, world, options), Error);
}

TEST(FlightConfig, OnlyMavnavGetsItsOwnController) {
  const sim::Mission m = sim::make_task("t4.1");
  const MissionWorld world(m, ".");
  FlightOptions options;
  const sim::LeeGains defaults;
  options.pipeline = "mavnav";
  EXPECT_NEAR(flight_config(options, world).gains.max_tilt_rad, 65.0 * M_PI / 180.0, 1e-12);
  for (const char* baseline : {"classic", "straight"}) {
    options.pipeline = baseline;
    const sim::LeeGains g = flight_config(options, world).gains;
    EXPECT_EQ(g.max_tilt_rad, defaults.max_tilt_rad) << baseline;
    EXPECT_EQ(g.position, defaults.position) << baseline;
    EXPECT_EQ(g.velocity, defaults.velocity) << baseline;
  }
}

}  // namespace
}  // namespace mavnav::pipeline
