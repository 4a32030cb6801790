// Scoring against hand-made logs whose metrics are worked out by hand.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "mavnav/sim/scoring.hpp"

namespace mavnav::sim {
namespace {

const Eigen::Vector3d kFirst(5, 0, 2);
const Eigen::Vector3d kSecond(10, 0, 2);

// 100 Hz log from 0 to 60 s; waypoint 0 published at 0, waypoint 1 at 30. `where(t)` gives the
// position, body rate is `rate` about x throughout.
template <typename Where>
std::vector<LogRow> make_log(Where where, double rate) {
  std::vector<LogRow> log;
  for (int k = 0; k <= 6000; ++k) {
    LogRow r;
    r.t_s = k * 0.01;
    r.position = where(r.t_s);
    r.body_rate = {rate, 0.0, 0.0};
    r.waypoint = r.t_s < 30.0 ? 0 : 1;
    log.push_back(r);
  }
  return log;
}

const std::vector<WaypointWindow> kWindows = {{kFirst, 0.0, 30.0}, {kSecond, 30.0, 60.0}};

TEST(Scoring, SettledWaypoint) {
  // Arrives 5 cm off the second waypoint 2 s after its publication and stays there.
  const auto log = make_log(
      [](double t) {
        if (t < 30.0) return kFirst;
        if (t < 32.0) return Eigen::Vector3d(kSecond + Eigen::Vector3d(1, 0, 0));
        return Eigen::Vector3d(kSecond + Eigen::Vector3d(0, 0.05, 0));
      },
      0.01);
  const TaskScore s = score_task(log, kWindows, false);
  ASSERT_EQ(s.waypoints.size(), 2u);
  EXPECT_FALSE(s.waypoints[0].in_average);
  EXPECT_TRUE(s.waypoints[1].settled);
  EXPECT_NEAR(s.waypoints[1].settling_time_s, 2.0, 1e-9);
  EXPECT_NEAR(s.waypoints[1].position_rms_m, 0.05, 1e-9);
  EXPECT_NEAR(s.waypoints[1].angular_rate_rms_rad_s, 0.01, 1e-9);
  // 2 s ≤ 0.5·10 s → 3.5; 0.05 m ≤ 0.5·0.2 m → 3.5; 0.01 ≤ 0.1·0.2 → 3.
  EXPECT_DOUBLE_EQ(s.settling_points, 3.5);
  EXPECT_DOUBLE_EQ(s.accuracy_points, 3.5);
  EXPECT_DOUBLE_EQ(s.angular_rate_points, 3.0);
  EXPECT_DOUBLE_EQ(s.total_points, 10.0);
  // The first waypoint, evaluated from 5 s: it sat on it from the start, settled at once.
  EXPECT_NEAR(s.waypoints[0].settling_time_s, 0.0, 1e-9);
}

TEST(Scoring, ShortVisitDoesNotCount) {
  // In the ball from 31 to 33 s (2 s < 3 s hold), out, back for good at 34 s.
  const auto log = make_log(
      [](double t) {
        if (t < 30.0) return kFirst;
        const bool inside = (t >= 31.0 && t < 33.0) || t >= 34.0;
        return inside ? kSecond : Eigen::Vector3d(kSecond + Eigen::Vector3d(0.5, 0, 0));
      },
      0.0);
  const TaskScore s = score_task(log, kWindows, false);
  EXPECT_NEAR(s.waypoints[1].settling_time_s, 4.0, 1e-9);
  EXPECT_NEAR(s.waypoints[1].position_rms_m, 0.0, 1e-12);
}

TEST(Scoring, NeverSettled) {
  // Hovers 0.3 m away: settling 1.01·10 s, RMS 0.3 m > cap → 1.01·0.2 m; rate 0.5 > cap.
  const auto log = make_log(
      [](double t) {
        return t < 30.0 ? kFirst : Eigen::Vector3d(kSecond + Eigen::Vector3d(0, 0, 0.3));
      },
      0.5);
  const TaskScore s = score_task(log, kWindows, false);
  EXPECT_FALSE(s.waypoints[1].settled);
  EXPECT_DOUBLE_EQ(s.waypoints[1].settling_time_s, 10.1);
  EXPECT_DOUBLE_EQ(s.waypoints[1].position_rms_m, 0.202);
  EXPECT_DOUBLE_EQ(s.waypoints[1].angular_rate_rms_rad_s, 0.202);
  EXPECT_DOUBLE_EQ(s.total_points, 0.0);
}

TEST(Scoring, LateEntryBeyondTheCapIsNotSettled) {
  // Enters at 41 s (11 s after publication) and stays: too late.
  const auto log = make_log(
      [](double t) {
        if (t < 30.0) return kFirst;
        return t >= 41.0 ? kSecond : Eigen::Vector3d(kSecond + Eigen::Vector3d(2, 0, 0));
      },
      0.0);
  const TaskScore s = score_task(log, kWindows, false);
  EXPECT_FALSE(s.waypoints[1].settled);
  // Measured from 40 s: one second 2 m off, nine on target → √(100·4/1000) m, capped.
  EXPECT_DOUBLE_EQ(s.waypoints[1].position_rms_m, 0.202);
}

TEST(Scoring, CollisionZeroesThePoints) {
  const auto log = make_log([](double t) { return t < 30.0 ? kFirst : kSecond; }, 0.0);
  const TaskScore clean = score_task(log, kWindows, false);
  EXPECT_DOUBLE_EQ(clean.total_points, 13.0);
  const TaskScore crashed = score_task(log, kWindows, true);
  EXPECT_TRUE(crashed.collided);
  EXPECT_DOUBLE_EQ(crashed.total_points, 0.0);
  EXPECT_NEAR(crashed.mean_settling_time_s, 0.0, 1e-12);  // metrics are still reported
}

TEST(Scoring, FirstWaypointIsLeftOutOfTheAverages) {
  // Never reaches the first waypoint; perfect on the second.
  const auto log =
      make_log([](double t) { return t < 30.0 ? Eigen::Vector3d(0, 0, 9) : kSecond; }, 0.0);
  const TaskScore s = score_task(log, kWindows, false);
  EXPECT_FALSE(s.waypoints[0].settled);
  EXPECT_DOUBLE_EQ(s.total_points, 13.0);
}

TEST(Scoring, PointBands) {
  const std::array<double, 3> p{5.0, 3.5, 1.5};
  EXPECT_EQ(metric_points(1.0, 10.0, p), 5.0);
  EXPECT_EQ(metric_points(1.0001, 10.0, p), 3.5);
  EXPECT_EQ(metric_points(5.0, 10.0, p), 3.5);
  EXPECT_EQ(metric_points(10.0, 10.0, p), 1.5);
  EXPECT_EQ(metric_points(10.1, 10.0, p), 0.0);
}

TEST(Scoring, CsvHeaderAndColumns) {
  std::vector<LogRow> log(2);
  log[1].t_s = 0.01;
  log[1].position = {1.5, -2.0, 3.25};
  log[1].waypoint = 3;
  std::ostringstream out;
  write_log_csv(out, log);
  std::istringstream in(out.str());
  std::string header, row0, row1;
  std::getline(in, header);
  std::getline(in, row0);
  std::getline(in, row1);
  EXPECT_EQ(header,
            "t,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,est_x,est_y,est_z,sp_x,sp_y,sp_z,"
            "w1,w2,w3,w4,w5,w6,wp");
  EXPECT_EQ(std::count(row1.begin(), row1.end(), ','), 26);
  EXPECT_EQ(row1.substr(0, 19), "0.01,1.5,-2,3.25,1,");
  EXPECT_EQ(row1.back(), '3');
}

}  // namespace
}  // namespace mavnav::sim
