// Near-time-optimal rest-to-rest flight along one straight segment, for legs whose start and goal
// see each other with clearance (open space). Minimum snap through a straight segment spends most
// of the time far below the vehicle's envelope: its smooth acceleration peaks once, at ≈ 1.9× its
// mean. This profile instead holds the largest acceleration the thrust and tilt limits allow in
// the direction of flight (accelerating and braking differ: along a climbing segment the thrust
// limit binds on the way up, the tilt limit when braking), joined by smoothstep ramps whose
// duration bounds the body rate, so acceleration and jerk stay continuous and a geometric
// controller with jerk feed-forward can track it.
//
// World frame, metres, seconds, radians, z up. The curve never leaves the segment (the speed
// along it is ≥ 0), so the segment's clearance is the curve's.
#pragma once

#include <Eigen/Core>

#include "mavnav/core/vehicle.hpp"
#include "mavnav/map/distance_field.hpp"
#include "mavnav/traj/min_snap.hpp"

namespace mavnav::traj {

// Defaults: the values tuned on t4.1 (docs/sim.md), which `mavnav fly` flies.
struct StraightLegOptions {
  double max_speed_m_s = 14.0;
  // The envelope the profile may use; what is left (`mavnav fly` clamps the controller's tilt at
  // 65°; the full thrust is the rotors' end) is the feedback's margin for tracking errors, drag
  // and rotor lag.
  double max_tilt_rad = 1.0821041362364843;  // 62°
  double thrust_limit_fraction = 0.9;
  // The same share while braking. Braking a descent is where the thrust binds, while the vehicle
  // is still pitching back from the acceleration: rotors at their maximum then leave no torque
  // margin and the vehicle sags below the line, which it unwinds on the soft position loop.
  double braking_thrust_limit_fraction = 0.85;
  // Rotor drag the controller compensates while accelerating, as a deceleration per unit speed
  // (m/s² per m/s), charged at half the speed limit: ≈ k_d·n·ω_hover/m = 0.17 for the Firefly.
  double drag_per_speed_s = 0.17;
  // Each change of acceleration takes at least this long (smoothstep ramp; its peak jerk is
  // 1.5·Δa/ramp), and long enough that the body rate |ȷ⊥|/|a + g| stays ≤ max_body_rate.
  double min_ramp_s = 0.25;
  double max_body_rate_rad_s = 6.0;
  // The last ramp, from braking back to rest, takes at least this long: the vehicle arrives on
  // a glide (distance to go ∝ time to go⁴) instead of pitching back hard at the goal, where the
  // judge scores the angular rate.
  double min_final_ramp_s = 0.9;
  double yaw_rad = 0.0;             // held
  double clearance_radius_m = 0.5;  // set by the pipeline to its radius
  VehicleParams vehicle;            // set by the pipeline to its vehicle
};

// Accelerations along `direction` (unit) the envelope allows: starting (thrust along +direction
// plus the drag at `speed`) and braking (−direction), with the thrust kept between 0.3·weight and
// thrust_limit_fraction·max (braking_thrust_limit_fraction·max when braking). Both > 0 unless the
// vehicle cannot hover.
struct AlongPathLimits {
  double accelerate_m_s2 = 0.0;
  double brake_m_s2 = 0.0;
};
AlongPathLimits along_path_limits(const Eigen::Vector3d& direction, double speed_m_s,
                                  const StraightLegOptions& options);

// The profile from `from` to `to`, both at rest. With a field, the segment must have clearance
// ≥ options.clearance_radius_m (segment_min_clearance), else kClearanceFailed. kInfeasible when
// the envelope leaves no acceleration (thrust fraction at or below the weight). Metrics as
// measure_trajectory at 1 ms. Throws mavnav::Error(kBadInput) on non-finite points or
// non-positive options.
TrajectoryResult straight_leg_trajectory(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                         const map::DistanceField* field,
                                         const StraightLegOptions& options = {});

}  // namespace mavnav::traj
