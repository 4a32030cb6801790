#include "mavnav/sim/scoring.hpp"

#include <cmath>
#include <cstdio>

#include "mavnav/core/error.hpp"

namespace mavnav::sim {
namespace {

// Half a log period of slack so that a window edge on a sample includes it.
constexpr double kEdge = 1e-6;

struct Rms {
  double position = 0.0;
  double rate = 0.0;
  bool any = false;
};

Rms window_rms(std::span<const LogRow> log, const Eigen::Vector3d& target, double from_s,
               double to_s) {
  double sum_position = 0.0;
  double sum_rate = 0.0;
  long n = 0;
  for (const auto& row : log) {
    if (row.t_s < from_s - kEdge) continue;
    if (row.t_s > to_s + kEdge) break;
    sum_position += (row.position - target).squaredNorm();
    sum_rate += row.body_rate.squaredNorm();
    ++n;
  }
  if (n == 0) return {};
  return {std::sqrt(sum_position / n), std::sqrt(sum_rate / n), true};
}

double capped(double value, double cap, double factor) {
  return value > cap ? factor * cap : value;
}

}  // namespace

double metric_points(double value, double cap, const std::array<double, 3>& points) {
  if (value <= 0.1 * cap) return points[0];
  if (value <= 0.5 * cap) return points[1];
  if (value <= cap) return points[2];
  return 0.0;
}

TaskScore score_task(std::span<const LogRow> log, std::span<const WaypointWindow> windows,
                     bool collided, const ScoringRules& rules) {
  TaskScore score;
  score.collided = collided;
  for (std::size_t i = 0; i < windows.size(); ++i) {
    const WaypointWindow& w = windows[i];
    if (!(w.end_s >= w.published_s) || (i > 0 && w.published_s < windows[i - 1].end_s - kEdge)) {
      throw Error(ErrorKind::kBadInput, "scoring: waypoint windows must be ordered, end ≥ start");
    }
    WaypointScore ws;
    ws.position = w.position;
    ws.published_s = w.published_s;
    ws.in_average = i > 0;
    const double evaluate_from = w.published_s + (i == 0 ? rules.first_waypoint_delay_s : 0.0);
    const double settle_by = evaluate_from + rules.settle_cap_s;

    // The first entry into the ball that is followed by settle_hold_s inside it.
    double entered_s = -1.0;
    double settled_at = -1.0;
    for (const auto& row : log) {
      if (row.t_s < evaluate_from - kEdge) continue;
      if (row.t_s > w.end_s + kEdge) break;
      const bool inside = (row.position - w.position).norm() <= rules.settle_radius_m;
      if (!inside) {
        entered_s = -1.0;
        if (row.t_s > settle_by + kEdge) break;
        continue;
      }
      if (entered_s < 0) {
        if (row.t_s > settle_by + kEdge) break;
        entered_s = row.t_s;
      }
      if (row.t_s - entered_s >= rules.settle_hold_s - kEdge) {
        settled_at = entered_s;
        break;
      }
    }
    ws.settled = settled_at >= 0;
    const double window_start = ws.settled ? settled_at : settle_by;
    ws.settling_time_s =
        ws.settled ? settled_at - evaluate_from : rules.over_cap_factor * rules.settle_cap_s;
    const double window_end = std::min(window_start + rules.accuracy_window_s, w.end_s);
    const Rms rms = window_rms(log, w.position, window_start, window_end);
    ws.position_rms_m = rms.any ? capped(rms.position, rules.position_cap_m, rules.over_cap_factor)
                                : rules.over_cap_factor * rules.position_cap_m;
    ws.angular_rate_rms_rad_s = rms.any
                                    ? capped(rms.rate, rules.rate_cap_rad_s, rules.over_cap_factor)
                                    : rules.over_cap_factor * rules.rate_cap_rad_s;
    score.waypoints.push_back(ws);
  }

  int counted = 0;
  for (const auto& ws : score.waypoints) {
    if (!ws.in_average) continue;
    score.mean_settling_time_s += ws.settling_time_s;
    score.mean_position_rms_m += ws.position_rms_m;
    score.mean_angular_rate_rms_rad_s += ws.angular_rate_rms_rad_s;
    ++counted;
  }
  if (counted > 0) {
    score.mean_settling_time_s /= counted;
    score.mean_position_rms_m /= counted;
    score.mean_angular_rate_rms_rad_s /= counted;
  } else {
    score.mean_settling_time_s = rules.over_cap_factor * rules.settle_cap_s;
    score.mean_position_rms_m = rules.over_cap_factor * rules.position_cap_m;
    score.mean_angular_rate_rms_rad_s = rules.over_cap_factor * rules.rate_cap_rad_s;
  }
  if (!collided) {
    score.settling_points =
        metric_points(score.mean_settling_time_s, rules.settle_cap_s, {5.0, 3.5, 1.5});
    score.accuracy_points =
        metric_points(score.mean_position_rms_m, rules.position_cap_m, {5.0, 3.5, 1.5});
    score.angular_rate_points =
        metric_points(score.mean_angular_rate_rms_rad_s, rules.rate_cap_rad_s, {3.0, 2.0, 1.0});
  }
  score.total_points = score.settling_points + score.accuracy_points + score.angular_rate_points;
  return score;
}

void write_log_csv(std::ostream& out, std::span<const LogRow> log) {
  out << "t,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,est_x,est_y,est_z,sp_x,sp_y,sp_z,"
         "w1,w2,w3,w4,w5,w6,wp\n";
  char buffer[32];
  const auto put = [&](double v) {
    std::snprintf(buffer, sizeof buffer, "%.17g", v);
    out << buffer << ',';
  };
  for (const auto& r : log) {
    put(r.t_s);
    for (int i = 0; i < 3; ++i) put(r.position[i]);
    for (int i = 0; i < 4; ++i) put(r.attitude_wxyz[i]);
    for (int i = 0; i < 3; ++i) put(r.velocity[i]);
    for (int i = 0; i < 3; ++i) put(r.body_rate[i]);
    for (int i = 0; i < 3; ++i) put(r.estimated_position[i]);
    for (int i = 0; i < 3; ++i) put(r.setpoint_position[i]);
    for (double w : r.rotor_speed_rad_s) put(w);
    out << r.waypoint << '\n';
  }
}

}  // namespace mavnav::sim
