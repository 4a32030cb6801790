#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "mavnav/core/error.hpp"
#include "mavnav/view/records.hpp"
#include "mavnav/view/view.hpp"

namespace mavnav::view {
namespace {

const char* kLogHeader =
    "t,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,est_x,est_y,est_z,sp_x,sp_y,sp_z,w1,w2,w3,w4,w5,w6,wp\n";

// A log moving along +x at 1 m/s with every rotor at `omega`, the set-point 0.1 m ahead in y.
std::string constant_log(int rows, double dt, double omega) {
  std::ostringstream s;
  s << kLogHeader;
  for (int i = 0; i < rows; ++i) {
    const double t = i * dt;
    s << t << ',' << t << ",0,1,1,0,0,0,1,0,0,0,0,0," << t << ",0,1," << t << ",0.1,1";
    for (int r = 0; r < 6; ++r) s << ',' << omega;
    s << ",0\n";
  }
  return s.str();
}

TEST(FlightLog, ReadsEveryColumnByName) {
  std::istringstream in(constant_log(3, 0.5, 500.0));
  const FlightLog log = read_flight_log_csv(in, "log");
  ASSERT_EQ(log.rows.size(), 3u);
  EXPECT_TRUE(log.has_attitude && log.has_velocity && log.has_estimate && log.has_setpoint &&
              log.has_rotor_speeds);
  EXPECT_DOUBLE_EQ(log.rows[2].t, 1.0);
  EXPECT_DOUBLE_EQ(log.rows[2].position.x(), 1.0);
  EXPECT_DOUBLE_EQ(log.rows[1].setpoint.y(), 0.1);
  EXPECT_DOUBLE_EQ(log.rows[1].rotor_speeds_rad_s[5], 500.0);
  EXPECT_EQ(log.rows[0].waypoint, 0);
}

TEST(FlightLog, EnergyMatchesClosedFormForConstantRotorSpeed) {
  const double omega = 548.0, dt = 0.01;
  const int rows = 101;  // 1 s
  std::istringstream in(constant_log(rows, dt, omega));
  const FlightLog log = read_flight_log_csv(in, "log");
  const std::vector<double> energy = cumulative_rotor_energy(log);
  // P = 6·k_f·k_m·ω³ for the whole second: 6·8.54858e-6·0.016·548³ ≈ 134.8 W.
  const double power = 6 * 8.54858e-6 * 0.016 * omega * omega * omega;
  EXPECT_DOUBLE_EQ(energy.front(), 0.0);
  EXPECT_NEAR(energy.back(), power * 1.0, 1e-9 * power);
  EXPECT_NEAR(energy[50], power * 0.5, 1e-9 * power);
  const FlightSummary s = summarize_flight(log);
  EXPECT_NEAR(s.energy_j, power, 1e-9 * power);
  EXPECT_NEAR(s.duration_s, 1.0, 1e-12);
  EXPECT_NEAR(s.track_length_m, 1.0, 1e-12);
  EXPECT_NEAR(s.max_speed_m_s, 1.0, 1e-12);
  EXPECT_NEAR(s.max_position_error_m, 0.1, 1e-12);
  EXPECT_NEAR(s.rms_position_error_m, 0.1, 1e-12);
  EXPECT_NEAR(s.final_position_error_m, 0.1, 1e-12);
  EXPECT_NEAR(s.max_estimate_error_m, 0.0, 1e-12);
}

TEST(FlightLog, OptionalColumnsMayBeAbsent) {
  std::istringstream in("t,x,y,z\n0,0,0,0\n1,3,4,0\n");
  const FlightLog log = read_flight_log_csv(in, "log");
  EXPECT_FALSE(log.has_setpoint || log.has_rotor_speeds || log.has_velocity);
  const FlightSummary s = summarize_flight(log);
  EXPECT_DOUBLE_EQ(s.track_length_m, 5.0);
  EXPECT_DOUBLE_EQ(s.max_speed_m_s, 5.0);  // from finite differences
  EXPECT_DOUBLE_EQ(s.energy_j, 0.0);
}

void expect_bad_input(const std::string& text, const std::string& needle) {
  std::istringstream in(text);
  try {
    (void)read_flight_log_csv(in, "bad.csv");
    FAIL() << "accepted: " << text;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kBadInput);
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.csv"), std::string::npos) << e.what();
  }
}

TEST(FlightLog, RejectsMalformedInput) {
  expect_bad_input("t,x,y\n0,0,0\n", "missing column 'z'");
  expect_bad_input("t,x,y,z\n0,0,0,nan\n", "not a finite number");
  expect_bad_input("t,x,y,z\n0,0,0,abc\n", "not a finite number");
  expect_bad_input("t,x,y,z\n0,0,0\n", "expected 4 cells");
  expect_bad_input("t,x,y,z\n1,0,0,0\n0.5,0,0,0\n", "time goes backwards");
  expect_bad_input("", "empty file");
}

TEST(FlightLog, RowLimitIsAResourceLimit) {
  std::istringstream in(constant_log(10, 0.1, 1.0));
  try {
    (void)read_flight_log_csv(in, "log", 5);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kResourceLimit);
  }
}

TEST(Trajectory, ReadsSetpointCsv) {
  std::istringstream in(
      "t,x,y,z,vx,vy,vz,ax,ay,az,yaw\n0,1,2,3,0,0,0,0,0,0,0\n0.5,1,2,4,0,3,4,0,0,1,0.25\n");
  const auto samples = read_trajectory_csv(in, "traj");
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_DOUBLE_EQ(samples[1].velocity.norm(), 5.0);
  EXPECT_DOUBLE_EQ(samples[1].yaw, 0.25);
  const auto metrics = trajectory_metrics(samples);
  ASSERT_EQ(metrics.size(), 3u);
  EXPECT_EQ(metrics[0].second, "0.50 s");
  EXPECT_EQ(metrics[1].second, "1.00 m");
  EXPECT_EQ(metrics[2].second, "5.00 m/s");
}

TEST(Plan, ReadsPlanJson) {
  std::istringstream in(R"({"status":"ok","planner":"astar","radius_m":0.5,"length_m":12.345,
    "min_clearance_m":null,"waypoints":[[0,0,1],[3,4,1]],"stats":{"plan_ms":1.5}})");
  const PlanRecord plan = read_plan_json(in, "plan.json");
  EXPECT_EQ(plan.status, "ok");
  ASSERT_EQ(plan.waypoints.size(), 2u);
  EXPECT_EQ(plan.waypoints[1], Eigen::Vector3d(3, 4, 1));
  EXPECT_DOUBLE_EQ(plan.radius_m, 0.5);
  bool saw_length = false;
  for (const auto& [label, value] : plan.metrics) {
    if (label == "path length") saw_length = value == "12.35 m" || value == "12.34 m";
    EXPECT_NE(label, "min clearance");  // null is left out, not shown as 0
  }
  EXPECT_TRUE(saw_length);
}

TEST(Plan, RejectsPlanWithoutWaypoints) {
  std::istringstream in(R"({"status":"ok"})");
  EXPECT_THROW((void)read_plan_json(in, "p"), Error);
  std::istringstream not_json("{");
  EXPECT_THROW((void)read_plan_json(not_json, "p"), Error);
  std::istringstream bad_point(R"({"waypoints":[[0,0]]})");
  EXPECT_THROW((void)read_plan_json(bad_point, "p"), Error);
}

}  // namespace
}  // namespace mavnav::view
