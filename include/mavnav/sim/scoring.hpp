// EuRoC Task 4 scoring, computed from the flight log, and the CSV log format.
//
// Per waypoint (published at t_pub, active until the next one is published):
// - settling time: from t_pub until the true position enters the 0.1 m ball and then stays in it
//   for 3 s; capped at 10 s — later or never → 1.01 × cap;
// - position RMS: of |p − waypoint| over the 10 s after settling (cap 0.2 m);
// - angular-rate RMS: of |ω_body| over the same window (cap 0.2 rad/s).
// A metric above its cap is reported as 1.01 × cap; a waypoint that never settled is measured
// over the 10 s starting at t_pub + cap. The first waypoint is evaluated from 5 s after its
// publication and left out of the averages. Each average scores 5 / 3.5 / 1.5 / 0 points when
// ≤ 0.1 / ≤ 0.5 / ≤ 1 / > 1 × its cap (angular rate: 3 / 2 / 1 / 0). Any collision → 0 points.
#pragma once

#include <Eigen/Core>
#include <array>
#include <ostream>
#include <span>
#include <vector>

namespace mavnav::sim {

// One 100 Hz log sample: true state (world; body rates), estimate, setpoint, rotors.
struct LogRow {
  double t_s = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector4d attitude_wxyz{1.0, 0.0, 0.0, 0.0};
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d body_rate = Eigen::Vector3d::Zero();
  Eigen::Vector3d estimated_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d setpoint_position = Eigen::Vector3d::Zero();
  std::array<double, 6> rotor_speed_rad_s{};
  int waypoint = -1;  // index of the active waypoint, −1 before the first is published
};

// Header `t,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,est_x,est_y,est_z,sp_x,sp_y,sp_z,w1..w6,wp`, then
// one line per row with round-trip precision.
void write_log_csv(std::ostream& out, std::span<const LogRow> log);

struct ScoringRules {
  double settle_radius_m = 0.1;
  double settle_hold_s = 3.0;
  double settle_cap_s = 10.0;
  double accuracy_window_s = 10.0;
  double position_cap_m = 0.2;
  double rate_cap_rad_s = 0.2;
  double first_waypoint_delay_s = 5.0;
  double over_cap_factor = 1.01;
};

struct WaypointWindow {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double published_s = 0.0;
  double end_s = 0.0;  // publication of the next waypoint / end of mission
};

struct WaypointScore {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double published_s = 0.0;
  bool settled = false;
  double settling_time_s = 0.0;         // capped as above
  double position_rms_m = 0.0;          // capped
  double angular_rate_rms_rad_s = 0.0;  // capped
  bool in_average = true;
};

struct TaskScore {
  std::vector<WaypointScore> waypoints;
  double mean_settling_time_s = 0.0;
  double mean_position_rms_m = 0.0;
  double mean_angular_rate_rms_rad_s = 0.0;
  double settling_points = 0.0;
  double accuracy_points = 0.0;
  double angular_rate_points = 0.0;
  double total_points = 0.0;
  bool collided = false;
};

// Points for `value` against `cap`: points[0] if ≤ 0.1·cap, [1] if ≤ 0.5·cap, [2] if ≤ cap, else 0.
double metric_points(double value, double cap, const std::array<double, 3>& points);

// Scores a log (rows in time order, uniform rate). Throws mavnav::Error on windows out of order.
TaskScore score_task(std::span<const LogRow> log, std::span<const WaypointWindow> windows,
                     bool collided, const ScoringRules& rules = {});

}  // namespace mavnav::sim
