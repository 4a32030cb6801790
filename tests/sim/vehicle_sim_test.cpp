// sim::VehicleSim, the externally stepped vehicle: checked against run_mission flying the same
// mission with a planner that never moves (both must log the same true states), and against
// hand-made contact cases.
#include <gtest/gtest.h>

#include "mavnav/sim/mission.hpp"
#include "mavnav/sim/vehicle_sim.hpp"

namespace mavnav::sim {
namespace {

class NoLeg : public LegPlanner {
 public:
  std::optional<Leg> plan_leg(const Eigen::Vector3d&, const Eigen::Vector3d&, double) override {
    return std::nullopt;
  }
};

Mission hover_mission() {
  Mission m = make_task("t4.1");
  m.settle_s = 2.0;  // publication of the first waypoint, never flown (NoLeg): hold throughout
  m.waypoints.resize(1);
  m.waypoints[0].duration_s = 1.0;
  return m;
}

TEST(VehicleSim, StepsLikeRunMissionWhileHolding) {
  const Mission m = hover_mission();
  MissionConfig config;
  config.seed = 7;
  NoLeg planner;
  const MissionResult reference = run_mission(m, config, planner);
  VehicleSim sim(m, config, nullptr);
  Setpoint hold;
  hold.position = m.start_position;
  // run_mission holds at the estimate when the leg fails at t = 2 s; up to then both hold start.
  for (const LogRow& row : reference.log) {
    if (row.t_s > 1.999) break;
    while (sim.time_s() < row.t_s - 1e-9) sim.step(hold);
    EXPECT_EQ(sim.truth().position, row.position) << row.t_s;
    EXPECT_EQ(sim.estimate().position, row.estimated_position) << row.t_s;
  }
  EXPECT_NEAR(sim.time_s(), 1.99, 1e-9);
  EXPECT_LT((sim.truth().position - m.start_position).norm(), 0.05);
  EXPECT_FALSE(sim.in_contact());
}

// The same in wind with the position integral and the hover gains of `mavnav fly`'s controller:
// the integral's state must follow run_mission's step for step (without it in VehicleSim, the
// 3 m/s wind pushes the two apart within the first second).
TEST(VehicleSim, StepsLikeRunMissionWithThePositionIntegralInWind) {
  Mission m = hover_mission();
  m.wind.mean_m_s = {3.0, -1.0, 0.0};
  m.wind.gust_sigma_m_s = 0.5;
  MissionConfig config;
  config.seed = 11;
  config.gains.position_integral.setConstant(1.0);
  config.gains.hover_position_xy = 2.5;
  config.gains.hover_velocity_xy = 3.0;
  NoLeg planner;
  const MissionResult reference = run_mission(m, config, planner);
  VehicleSim sim(m, config, nullptr);
  Setpoint hold;
  hold.position = m.start_position;
  int compared = 0;
  for (const LogRow& row : reference.log) {
    if (row.t_s > 1.999) break;
    while (sim.time_s() < row.t_s - 1e-9) sim.step(hold);
    EXPECT_EQ(sim.truth().position, row.position) << row.t_s;
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

TEST(VehicleSim, ATakeOffIsNoContactButFlyingIntoTheGroundIs) {
  Mission m = hover_mission();
  m.start_position = {0.0, 0.0, 0.0};
  m.start_on_ground = true;
  const MissionConfig config;
  VehicleSim sim(m, config, nullptr);
  Setpoint up;
  up.position = {0.0, 0.0, 1.5};
  bool contact = false;
  for (int k = 0; k < 4000; ++k) {  // 4 s: clear of the ground (z > collision radius 0.33 m)
    sim.step(up);
    contact = contact || sim.contact_began();
  }
  EXPECT_FALSE(contact);
  EXPECT_GT(sim.truth().position.z(), 1.0);
  Setpoint down;
  down.position = {0.0, 0.0, -1.0};
  int episodes = 0;
  for (int k = 0; k < 4000; ++k) {
    sim.step(down);
    episodes += sim.contact_began() ? 1 : 0;
  }
  EXPECT_GE(episodes, 1);
  EXPECT_LT(sim.clearance(), config.vehicle.collision_radius_m);
}

TEST(VehicleSim, JudgedClearanceOfTheGroundPlaneIsTheHeight) {
  EXPECT_DOUBLE_EQ(judged_clearance(nullptr, {3.0, -2.0, 0.75}, 0.33), 0.75);
}

}  // namespace
}  // namespace mavnav::sim
