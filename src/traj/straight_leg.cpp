#include "mavnav/traj/straight_leg.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mavnav/core/error.hpp"

namespace mavnav::traj {
namespace {

// The thrust never drops below this share of the weight: near zero thrust the rotors have no
// torque left to steer (and falling faster than this is never the way to a waypoint).
constexpr double kMinSpecificForce = 0.3 * kGravity;

// One phase of the profile: the acceleration along the segment moves from `from` to `to` along
// smoothstep 3τ² − 2τ³ (constant when equal).
struct Phase {
  double duration = 0.0;
  double from = 0.0;
  double to = 0.0;
};

struct State {
  double distance = 0.0;
  double speed = 0.0;
};

// ∫ of the smoothstep over [0, 1] is ½, its double integral ∫∫ is 3/20.
State advance(const State& s, const Phase& p) {
  const double delta = p.to - p.from;
  const double t = p.duration;
  return {s.distance + t * s.speed + t * t * (0.5 * p.from + 0.15 * delta),
          s.speed + t * (p.from + 0.5 * delta)};
}

// Largest a ≥ 0 with m·|a·u + g·ẑ| ≤ thrust and ∠(a·u + g·ẑ, ẑ) ≤ tilt. The feasible set is an
// interval from 0 (thrust ball ∩ tilt cone is convex and holds g·ẑ), found by bisection.
double largest_acceleration(const Eigen::Vector3d& u, double thrust_n, double tilt_rad,
                            double mass) {
  const auto ok = [&](double a) {
    const Eigen::Vector3d f = a * u + Eigen::Vector3d(0.0, 0.0, kGravity);
    return mass * f.norm() <= thrust_n && f.norm() >= kMinSpecificForce && f.z() > 0.0 &&
           std::atan2(f.head<2>().norm(), f.z()) <= tilt_rad;
  };
  if (!ok(0.0)) return 0.0;
  double lo = 0.0;
  double hi = 200.0;
  if (ok(hi)) return hi;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (ok(mid) ? lo : hi) = mid;
  }
  return lo;
}

// Largest |u⊥f|/|f| for f = a·u + g·ẑ, a between 0 and `accel`: the thrust axis turns at
// |ȷ⊥|/|f| and the jerk is along u, so this times |ȷ| is the body rate during a ramp.
double largest_turn_per_jerk(const Eigen::Vector3d& u, double accel) {
  double largest = 0.0;
  for (int i = 0; i <= 32; ++i) {
    const Eigen::Vector3d f = accel * i / 32.0 * u + Eigen::Vector3d(0.0, 0.0, kGravity);
    const Eigen::Vector3d b3 = f.normalized();
    largest = std::max(largest, (u - u.dot(b3) * b3).norm() / f.norm());
  }
  return largest;
}

struct Profile {
  std::array<Phase, 7> phases{};
  double distance = 0.0;
};

// Speeds up to `peak`, cruises for `cruise_s`, brakes to rest. A peak below what one pair of
// ramps gives is reached with a lower acceleration, so every ramp keeps its duration.
Profile make_profile(double peak, double cruise_s, double accelerate, double brake,
                     double ramp_up_s, double ramp_down_s, double final_ramp_s) {
  const double a1 = std::min(accelerate, peak / ramp_up_s);
  const double a2 = std::min(brake, 2.0 * peak / (ramp_down_s + final_ramp_s));
  const double hold1 = std::max(0.0, peak / a1 - ramp_up_s);
  const double hold2 = std::max(0.0, peak / a2 - 0.5 * (ramp_down_s + final_ramp_s));
  Profile p;
  p.phases = {Phase{ramp_up_s, 0.0, a1},    Phase{hold1, a1, a1},         Phase{ramp_up_s, a1, 0.0},
              Phase{cruise_s, 0.0, 0.0},    Phase{ramp_down_s, 0.0, -a2}, Phase{hold2, -a2, -a2},
              Phase{final_ramp_s, -a2, 0.0}};
  State s;
  for (const Phase& phase : p.phases) s = advance(s, phase);
  p.distance = s.distance;
  return p;
}

TrajectoryResult fail(TrajectoryStatus status, std::string reason,
                      std::chrono::steady_clock::time_point started) {
  TrajectoryResult r;
  r.status = status;
  r.reason = std::move(reason);
  r.metrics.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return r;
}

}  // namespace

AlongPathLimits along_path_limits(const Eigen::Vector3d& direction, double speed_m_s,
                                  const StraightLegOptions& o) {
  const double mass = o.vehicle.total_mass_kg();
  const double thrust = o.vehicle.max_thrust_n() * o.thrust_limit_fraction;
  AlongPathLimits l;
  // Accelerating, the thrust also pays the rotor drag at the peak speed (the controller's
  // feed-forward adds it); braking, the drag helps and is not counted.
  l.accelerate_m_s2 = std::max(0.0, largest_acceleration(direction, thrust, o.max_tilt_rad, mass) -
                                        o.drag_per_speed_s * speed_m_s);
  l.brake_m_s2 = largest_acceleration(
      -direction, o.vehicle.max_thrust_n() * o.braking_thrust_limit_fraction, o.max_tilt_rad, mass);
  return l;
}

TrajectoryResult straight_leg_trajectory(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                         const map::DistanceField* field,
                                         const StraightLegOptions& o) {
  const auto started = std::chrono::steady_clock::now();
  if (!from.allFinite() || !to.allFinite() || !std::isfinite(o.yaw_rad)) {
    throw Error(ErrorKind::kBadInput, "straight leg: points and yaw must be finite");
  }
  for (const double v :
       {o.max_speed_m_s, o.max_tilt_rad, o.thrust_limit_fraction, o.braking_thrust_limit_fraction,
        o.min_ramp_s, o.max_body_rate_rad_s, o.min_final_ramp_s}) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw Error(ErrorKind::kBadInput,
                  "straight leg: speed, tilt, thrust fraction, ramp and body rate must be positive "
                  "and finite");
    }
  }
  if (!(o.drag_per_speed_s >= 0.0) || !std::isfinite(o.drag_per_speed_s) ||
      !(o.clearance_radius_m >= 0.0) || o.max_tilt_rad >= 1.5707963267948966) {
    throw Error(ErrorKind::kBadInput,
                "straight leg: drag and radius must be ≥ 0, the tilt below 90°");
  }
  const Eigen::Vector3d delta = to - from;
  const double length = delta.norm();
  TrajectoryResult r;
  r.waypoints = {from, to};
  r.metrics.path_length_m = length;
  r.metrics.min_clearance_m = std::numeric_limits<double>::infinity();
  if (field != nullptr) {
    r.metrics.min_clearance_m =
        length > 0.0 ? field->segment_min_clearance(from, to) : field->clearance(from);
    if (r.metrics.min_clearance_m < o.clearance_radius_m) {
      return fail(TrajectoryStatus::kClearanceFailed,
                  "the segment's clearance " + std::to_string(r.metrics.min_clearance_m) +
                      " m is below the radius " + std::to_string(o.clearance_radius_m) + " m",
                  started);
    }
  }
  if (length < 1e-6) {
    r.status = TrajectoryStatus::kOk;
    r.trajectory = Trajectory::stationary(to, o.yaw_rad);
    r.metrics.max_thrust_n = o.vehicle.total_mass_kg() * kGravity;
    return r;
  }
  const Eigen::Vector3d u = delta / length;
  // The drag is charged at half the speed limit, its mean while accelerating to it: over the
  // last part of the ramp-up the tilt then exceeds the limit by the drag's share (≈ 1° per m/s
  // above that), which the controller's own limit (60°) absorbs.
  const AlongPathLimits limits = along_path_limits(u, 0.5 * o.max_speed_m_s, o);
  if (limits.accelerate_m_s2 < 0.1 || limits.brake_m_s2 < 0.1) {
    return fail(TrajectoryStatus::kInfeasible,
                "the thrust and tilt envelope leaves no acceleration along the segment", started);
  }
  // Peak jerk of a smoothstep ramp is 1.5·Δa/ramp; the thrust axis turns at |ȷ⊥|/|a + g|.
  const auto ramp = [&](double accel, const Eigen::Vector3d& along) {
    return std::max(o.min_ramp_s,
                    1.5 * accel * largest_turn_per_jerk(along, accel) / o.max_body_rate_rad_s);
  };
  const double ramp_up = ramp(limits.accelerate_m_s2, u);
  const double ramp_down = ramp(limits.brake_m_s2, -u);
  const double final_ramp = std::max(ramp_down, o.min_final_ramp_s);
  const auto profile_at = [&](double peak) {
    return make_profile(peak, 0.0, limits.accelerate_m_s2, limits.brake_m_s2, ramp_up, ramp_down,
                        final_ramp);
  };
  // The distance grows with the peak speed: the largest peak whose ramps fit in the length, the
  // rest of which is cruised.
  double peak = o.max_speed_m_s;
  if (profile_at(peak).distance > length) {
    double lo = 0.0;
    double hi = peak;
    for (int i = 0; i < 100; ++i) {
      const double mid = 0.5 * (lo + hi);
      (profile_at(mid).distance <= length ? lo : hi) = mid;
    }
    peak = lo;
  }
  if (!(peak > 0.0)) {
    return fail(TrajectoryStatus::kInfeasible, "no peak speed fits the segment", started);
  }
  const Profile base = profile_at(peak);
  const double cruise = std::max(0.0, length - base.distance) / peak;
  const Profile profile = make_profile(peak, cruise, limits.accelerate_m_s2, limits.brake_m_s2,
                                       ramp_up, ramp_down, final_ramp);

  constexpr int kCoefficients = 6;
  std::vector<double> durations;
  std::vector<double> coefficients;
  State s;
  for (const Phase& phase : profile.phases) {
    if (phase.duration <= 1e-9) {
      s = advance(s, phase);
      continue;
    }
    const double t = phase.duration;
    const double d = phase.to - phase.from;
    // s(τ) = s0 + T·v0·τ + T²·(a0·τ²/2 + Δ·(τ⁴/4 − τ⁵/10)).
    const std::array<double, kCoefficients> along{
        s.distance, t * s.speed, t * t * 0.5 * phase.from, 0.0, t * t * 0.25 * d, -t * t * 0.1 * d};
    for (int axis = 0; axis < 3; ++axis) {
      for (int m = 0; m < kCoefficients; ++m) {
        coefficients.push_back((m == 0 ? from[axis] : 0.0) + along[m] * u[axis]);
      }
    }
    coefficients.push_back(o.yaw_rad);
    for (int m = 1; m < kCoefficients; ++m) coefficients.push_back(0.0);
    durations.push_back(t);
    s = advance(s, phase);
  }
  r.trajectory = Trajectory(kCoefficients, std::move(durations), std::move(coefficients));
  const double clearance = r.metrics.min_clearance_m;
  r.metrics = measure_trajectory(r.trajectory, o.vehicle, 0.001);
  r.metrics.min_clearance_m = clearance;
  r.metrics.path_length_m = length;
  r.metrics.lower_bound_s =
      std::sqrt(2.0 * length * (1.0 / limits.accelerate_m_s2 + 1.0 / limits.brake_m_s2));
  r.status = TrajectoryStatus::kOk;
  r.metrics.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return r;
}

}  // namespace mavnav::traj
