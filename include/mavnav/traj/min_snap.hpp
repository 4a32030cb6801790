// Flyable trajectories through a path's waypoints: minimum-snap polynomials (Mellinger & Kumar
// 2011) solved in closed form (Richter, Bry & Roy 2016), with a time allocation that keeps the
// speed, acceleration and vehicle limits, and a clearance check against the distance field that
// inserts path points where the smooth curve leaves the corridor (Richter et al. §4).
//
// The planner's path is collision-free as straight segments; flying it through a PID controller
// stops the vehicle at every node. This module turns it into one smooth trajectory a position
// controller can track: continuous up to the minimised derivative (snap by default) at every inner
// waypoint, at rest at both ends unless a start velocity/acceleration is given (replanning).
//
// Guarantees of generate_trajectory() when the status is kOk (world frame, SI units):
// - the trajectory passes through every waypoint (after removing consecutive duplicates) in order;
// - at samples no further apart than TrajectoryOptions::limit_check_step_s: speed ≤ max_speed,
//   |acceleration| ≤ max_acceleration, thrust m·|a + g·ẑ| ≤ thrust_limit_fraction·max thrust,
//   tilt ≤ vehicle.max_tilt_rad and the flatness body-rate estimate ≤ vehicle.max_body_rate;
// - with a field, every point of the curve has clearance ≥ clearance_radius_m: consecutive samples
//   are joined by chords checked with DistanceField::segment_min_clearance, and the chord's
//   distance from the curve (≤ Δt²·max|a|/8) is added to the radius.
// Otherwise the status says why and the trajectory is empty: a colliding or over-limit trajectory
// is never returned. Same input, same output (no randomness, no thread-count dependence).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "mavnav/core/vehicle.hpp"
#include "mavnav/map/distance_field.hpp"
#include "mavnav/traj/trajectory.hpp"

namespace mavnav::traj {

enum class YawMode {
  kConstant,    // hold start_yaw_rad throughout
  kFollowPath,  // turn from start_yaw_rad to face along the path (corners: the bisector)
};

struct TrajectoryOptions {
  double max_speed_m_s = 2.0;
  double max_acceleration_m_s2 = 2.0;
  // The derivative whose squared integral is minimised (1 velocity … 4 snap … 6); pieces have
  // 2·(d + 1) coefficients and derivatives 0..d are continuous at inner waypoints.
  int minimised_derivative = 4;
  double sample_rate_hz = 100.0;  // for the setpoint writers (the CLI's --rate)
  double clearance_radius_m = 0.5;
  // Path points inserted where the curve violates the clearance; each round re-solves once.
  int max_resolves = 40;
  // Candidate time allocations evaluated (one solve and a coarse limit scan each) per solve of
  // the path: the profile search plus per-piece refinement.
  int time_allocation_iterations = 60;
  // Path segments longer than this are split into equal pieces, so the trajectory can cruise
  // at max speed and stays near the (collision-free) path.
  double max_segment_length_m = 1.0;
  // Upper bound on the time between samples of the limit check (also limited to 1/64 segment).
  double limit_check_step_s = 0.01;
  // Upper bound on the chord length between clearance samples (m).
  double clearance_check_spacing_m = 0.1;
  // The limits are enforced with this relative margin so that they still hold between samples.
  double limit_margin = 0.01;
  double thrust_limit_fraction = 1.0;
  Eigen::Vector3d start_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d start_acceleration = Eigen::Vector3d::Zero();
  YawMode yaw_mode = YawMode::kConstant;
  double start_yaw_rad = 0.0;
  VehicleParams vehicle;
};

enum class TrajectoryStatus { kOk, kInfeasible, kClearanceFailed };
const char* to_string(TrajectoryStatus status);

// Extremes over the limit-check samples. Clearance is a lower bound over the whole curve
// (+inf without a field).
struct TrajectoryMetrics {
  double duration_s = 0.0;
  double max_speed_m_s = 0.0;
  double max_acceleration_m_s2 = 0.0;
  double max_thrust_n = 0.0;
  double max_tilt_rad = 0.0;
  double max_body_rate_rad_s = 0.0;
  double min_clearance_m = 0.0;
  int resolves = 0;  // clearance rounds that inserted waypoints and re-solved
  int segments = 0;  // polynomial pieces of the final trajectory
  double path_length_m = 0.0;
  double lower_bound_s = 0.0;  // bang-bang bound L/v_max + v_max/a_max along the path
  double solve_ms = 0.0;       // wall-clock time of generate_trajectory (not deterministic)
};

struct TrajectoryResult {
  TrajectoryStatus status = TrajectoryStatus::kInfeasible;
  std::string reason;  // empty when ok
  Trajectory trajectory;
  TrajectoryMetrics metrics;
  std::vector<Eigen::Vector3d> waypoints;  // those actually passed through, incl. inserted ones
  [[nodiscard]] bool ok() const { return status == TrajectoryStatus::kOk; }
};

// Plans the trajectory through `waypoints` (world frame). `field` may be null: no clearance check.
// Throws mavnav::Error (kBadInput) on empty or non-finite waypoints and non-physical options;
// everything that merely cannot be flown is reported through the status.
TrajectoryResult generate_trajectory(const std::vector<Eigen::Vector3d>& waypoints,
                                     const map::DistanceField* field,
                                     const TrajectoryOptions& options = {});

// Boundary states of a fixed-time solve: derivatives 1..3 at the start (higher ones are zero);
// the end is always at rest.
struct StartState {
  Eigen::Vector4d velocity = Eigen::Vector4d::Zero();      // x, y, z, yaw
  Eigen::Vector4d acceleration = Eigen::Vector4d::Zero();  // x, y, z, yaw
};

// The unconstrained minimum-derivative QP for fixed segment durations (s), closed form: the free
// end derivatives of all inner waypoints from one block-tridiagonal solve shared by the four
// dimensions. `points` are (x, y, z, yaw); durations.size() + 1 == points.size(). Throws
// mavnav::Error on bad sizes, non-positive durations or a derivative outside [1, 6].
Trajectory solve_min_derivative(const std::vector<Eigen::Vector4d>& points,
                                const std::vector<double>& durations, int minimised_derivative,
                                const StartState& start = {});

// Evaluates the limits of any trajectory at samples at most `max_step_s` apart (plus every
// segment's ends): speed, acceleration, thrust m·|a + g·ẑ|, tilt of that thrust from ẑ, and the
// body rate from differential flatness, |ω| ≈ √(|ȷ⊥|²/|a + g·ẑ|² + (ψ̇·ẑ_b·ẑ)²).
TrajectoryMetrics measure_trajectory(const Trajectory& trajectory, const VehicleParams& vehicle,
                                     double max_step_s);

// The stop-at-each-waypoint baseline: straight lines, each with a trapezoidal (or triangular)
// speed profile from rest to rest. Quadratic pieces; yaw held at `yaw_rad`. Throws mavnav::Error
// on non-positive limits or non-finite waypoints.
Trajectory trapezoid_trajectory(const std::vector<Eigen::Vector3d>& waypoints, double max_speed,
                                double max_acceleration, double yaw_rad = 0.0);

// The bang-bang lower bound on the duration of any trajectory along a path of length L that
// starts and ends at rest with |v| ≤ v_max and |a| ≤ a_max: L/v_max + v_max/a_max, or 2·√(L/a_max)
// when the path is too short to reach v_max.
double bang_bang_lower_bound(double path_length, double max_speed, double max_acceleration);

// The metrics, status and reason as the CLI reports them.
nlohmann::json to_json(const TrajectoryResult& result);

}  // namespace mavnav::traj
