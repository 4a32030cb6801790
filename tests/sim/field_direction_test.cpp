// SafeguardOptions::field_direction: where set, the potential field pushes along the hook's
// direction instead of ∇clearance (the harmonic safeguard plugs in here; pipeline tests cover the
// harmonic field itself). Hovering 0.6 m above the ground, inside the field's 0.75 m influence, the
// local field lifts the vehicle; a hook pointing along +x moves it sideways instead.
#include <gtest/gtest.h>

#include <cmath>

#include "mavnav/sim/mission.hpp"

namespace mavnav::sim {
namespace {

Mission low_hover_mission() {
  Mission m;
  m.name = "low-hover";
  m.start_position = {0, 0, 0.6};
  m.settle_s = 1.0;
  m.waypoints = {{Eigen::Vector3d(0, 0, 0.6), 8.0, 0.0}};
  m.pose_sensors.emplace_back();
  return m;
}

TEST(FieldDirection, ReplacesTheLocalRepulsionWhereItAnswers) {
  StraightLinePlanner planner;
  MissionConfig config;
  config.safeguard.potential_field = true;
  config.safeguard.emergency_stop = false;
  const MissionResult local = run_mission(low_hover_mission(), config, planner);
  // The ground is the only obstacle: the local field pushes straight up.
  EXPECT_GT(local.log.back().position.z(), 0.6 + 0.05);
  EXPECT_LT(std::abs(local.log.back().position.x()), 0.02);

  int calls = 0;
  int other_waypoints = 0;
  config.safeguard.field_direction = [&](int waypoint, const Eigen::Vector3d&) {
    ++calls;
    other_waypoints += waypoint != 0 ? 1 : 0;
    return std::optional<Eigen::Vector3d>(Eigen::Vector3d::UnitX());
  };
  const MissionResult guided = run_mission(low_hover_mission(), config, planner);
  EXPECT_GT(calls, 0);
  EXPECT_EQ(other_waypoints, 0);
  EXPECT_GT(guided.log.back().position.x(), 0.05);
  EXPECT_LT(std::abs(guided.log.back().position.z() - 0.6), 0.03);

  // nullopt everywhere: the local field after all, bit-identical.
  config.safeguard.field_direction = [](int, const Eigen::Vector3d&) {
    return std::optional<Eigen::Vector3d>();
  };
  const MissionResult fallback = run_mission(low_hover_mission(), config, planner);
  EXPECT_EQ(fallback.log.back().position, local.log.back().position);
}

}  // namespace
}  // namespace mavnav::sim
