// Whole missions: the EuRoC empty-world tasks with the straight-line planner, determinism,
// take-off from the ground, waypoint-following legs and the emergency stop.
#include <gtest/gtest.h>

#include <sstream>

#include "mavnav/core/error.hpp"
#include "mavnav/map/distance_field.hpp"
#include "mavnav/sim/mission.hpp"

namespace mavnav::sim {
namespace {

TEST(Mission, TasksAreDefinedAsIssued) {
  const Mission t41 = make_task("t4.1");
  ASSERT_EQ(t41.waypoints.size(), 4u);
  EXPECT_EQ(t41.waypoints[1].position, Eigen::Vector3d(20, 20, 1));
  EXPECT_EQ(t41.pose_sensors.size(), 1u);
  EXPECT_EQ(make_task("t4.2").pose_sensors.size(), 2u);
  const Mission t43 = make_task("t4.3");
  EXPECT_TRUE(t43.start_on_ground);
  EXPECT_EQ(t43.waypoints[0].position, Eigen::Vector3d(2, -27, 15));
  EXPECT_DOUBLE_EQ(t43.waypoints[3].duration_s, 110.0);
  EXPECT_THROW(make_task("t4.4"), Error);
}

TEST(Mission, EmptyWorldTasksFlyWithoutCollision) {
  StraightLinePlanner planner;
  for (const char* task : {"t4.1", "t4.2"}) {
    for (std::uint64_t seed : {1u, 2u}) {
      MissionConfig config;
      config.seed = seed;
      const MissionResult r = run_mission(make_task(task), config, planner);
      SCOPED_TRACE(std::string(task) + " seed " + std::to_string(seed));
      EXPECT_FALSE(r.collided);
      EXPECT_GT(r.min_clearance_m, 0.33);
      ASSERT_EQ(r.score.waypoints.size(), 4u);
      for (const auto& w : r.score.waypoints) {
        EXPECT_TRUE(w.settled);
        EXPECT_LT(w.position_rms_m, 0.05);
      }
      EXPECT_GT(r.score.total_points, 0.0);
      EXPECT_LT(r.max_estimate_error_m, 0.1);
      EXPECT_EQ(r.log.size(), 27001u);  // 270 s at 100 Hz plus t = 0
      if (std::string(task) == "t4.2") {
        // Sensor 0 freezes at 100 s: failed at its next (bit-identical) fix, sensor 1 takes over.
        ASSERT_GE(r.sensor_events.size(), 2u);
        EXPECT_EQ(r.sensor_events[0].sensor, 0);
        EXPECT_EQ(r.sensor_events[0].reason, FailureReason::kFrozen);
        EXPECT_GE(r.sensor_events[0].t_s, 100.0);
        EXPECT_LE(r.sensor_events[0].t_s, 100.05);
        EXPECT_EQ(r.final_active_sensor, 1);
      } else {
        EXPECT_TRUE(r.sensor_events.empty());
      }
    }
  }
}

Mission short_mission() {
  Mission m = make_task("t4.1");
  m.settle_s = 2.0;
  m.waypoints = {{Eigen::Vector3d(3, 1, 2), 8.0, 0.0}};
  return m;
}

std::string csv(const MissionResult& r) {
  std::ostringstream out;
  write_log_csv(out, r.log);
  return out.str();
}

TEST(Mission, BitIdenticalForASeed) {
  StraightLinePlanner planner;
  MissionConfig config;
  config.seed = 42;
  const MissionResult a = run_mission(short_mission(), config, planner);
  const MissionResult b = run_mission(short_mission(), config, planner);
  EXPECT_EQ(csv(a), csv(b));
  EXPECT_EQ(a.energy_j, b.energy_j);
  config.seed = 43;
  EXPECT_NE(csv(run_mission(short_mission(), config, planner)), csv(a));
}

TEST(Mission, EnergyOfAHoverMatchesClosedForm) {
  // Hovering at ω_h: power 6·k_f·k_m·ω_h³ — the flight's energy stays within 2 % of it.
  Mission m = short_mission();
  m.waypoints = {{m.start_position, 10.0, 0.0}};
  StraightLinePlanner planner;
  MissionConfig config;
  const MissionResult r = run_mission(m, config, planner);
  const VehicleParams v;
  const double w = std::sqrt(v.total_mass_kg() * 9.81 / (6 * v.thrust_coefficient));
  const double expected = 6 * v.thrust_coefficient * v.moment_coefficient * w * w * w * 12.0;
  EXPECT_NEAR(r.energy_j, expected, 0.02 * expected);
}

// A 12×8×6 m world at 0.25 m: ground layer, optionally a slab over the start or a wall at x = 4.
struct SmallWorld {
  map::VoxelGrid grid;
  std::unique_ptr<map::DistanceField> field;
  SmallWorld(bool slab, bool wall)
      : grid(map::Index3(48, 32, 24), 0.25, Eigen::Vector3d(-4, -4, 0), map::VoxelState::kFree) {
    for (int x = 0; x < 48; ++x) {
      for (int y = 0; y < 32; ++y) {
        grid.set_state(map::Index3(x, y, 0), map::VoxelState::kOccupied);
        for (int z = 0; z < 24; ++z) {
          const Eigen::Vector3d c = grid.centre(map::Index3(x, y, z));
          const bool in_slab = slab && z == 6 && std::abs(c.x()) < 1 && std::abs(c.y()) < 1;
          const bool in_wall = wall && c.x() > 4.0 && c.x() < 4.5;
          if (in_slab || in_wall) grid.set_state(map::Index3(x, y, z), map::VoxelState::kOccupied);
        }
      }
    }
    field = std::make_unique<map::DistanceField>(grid, map::UnknownPolicy::kFree);
  }
};

Mission ground_start() {
  Mission m = make_task("t4.1");
  m.start_position = {0.0, 0.0, 0.18};
  m.start_on_ground = true;
  m.settle_s = 6.0;
  m.waypoints = {{Eigen::Vector3d(2, 1, 1.5), 12.0, 0.0}};
  return m;
}

TEST(Mission, TakesOffFromInsideTheGroundLayer) {
  const SmallWorld world(false, false);
  StraightLinePlanner planner(2.0, 2.0);
  MissionConfig config;
  config.field = world.field.get();
  const MissionResult r = run_mission(ground_start(), config, planner);
  // Ground cubes end at 0.25 m: clearance 0.53 m first reached at ≈0.78 m, below the 1.18 m
  // take-off.
  EXPECT_NEAR(r.takeoff_height_m, 1.18, 1e-9);
  EXPECT_FALSE(r.collided);
  EXPECT_TRUE(r.score.waypoints[0].settled);
  EXPECT_LT((r.log.back().position - Eigen::Vector3d(2, 1, 1.5)).norm(), 0.1);
}

TEST(Mission, RejectsABlockedTakeOffColumn) {
  const SmallWorld world(true, false);  // slab at z ∈ [1.5, 1.75) over the start
  StraightLinePlanner planner;
  MissionConfig config;
  config.field = world.field.get();
  EXPECT_THROW(run_mission(ground_start(), config, planner), Error);
}

class WaypointListPlanner : public LegPlanner {
 public:
  std::optional<Leg> plan_leg(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                              double) override {
    Leg leg;
    leg.mode = Leg::Mode::kWaypoints;
    for (int i = 1; i <= 20; ++i) leg.waypoints.push_back(from + (to - from) * (i / 20.0));
    return leg;
  }
};

TEST(Mission, FollowsWaypointLists) {
  WaypointListPlanner planner;
  MissionConfig config;
  Mission m = short_mission();
  m.waypoints[0].duration_s = 20.0;
  const MissionResult r = run_mission(m, config, planner);
  EXPECT_FALSE(r.collided);
  EXPECT_TRUE(r.score.waypoints[0].settled);
  EXPECT_LT((r.log.back().position - m.waypoints[0].position).norm(), 0.1);
}

TEST(Mission, EmergencyStopHoldsBeforeAWall) {
  const SmallWorld world(false, true);
  StraightLinePlanner planner(2.0, 2.0);  // blind: straight through the wall at x = 4
  MissionConfig config;
  config.field = world.field.get();
  Mission m = short_mission();
  m.start_position = {0, 0, 2};
  m.waypoints = {{Eigen::Vector3d(7, 0, 2), 20.0, 0.0}};
  const MissionResult r = run_mission(m, config, planner);
  EXPECT_GE(r.emergency_stops, 1);
  EXPECT_FALSE(r.collided);
  EXPECT_GT(r.min_clearance_m, 0.33 + 0.1);  // the margin keeps stop/replan cycles off the wall
  EXPECT_LT(r.log.back().position.x(), 4.0 - 0.33);
  config.safeguard.emergency_stop = false;
  EXPECT_TRUE(run_mission(m, config, planner).collided);
}

TEST(Mission, JsonNamesTheScore) {
  StraightLinePlanner planner;
  const MissionResult r = run_mission(short_mission(), MissionConfig{}, planner);
  const std::string json = r.to_json();
  EXPECT_NE(json.find("\"points\""), std::string::npos);
  EXPECT_NE(json.find("\"settling_time_s\""), std::string::npos);
}

}  // namespace
}  // namespace mavnav::sim
