// Pipelines: a planner, path post-processing and a trajectory generator put together as the
// on-board leg planner the flight simulator calls whenever a waypoint is published.
//
// `mavnav` plans from the current state estimate to the waypoint on the planning field (unknown
// space as occupied), shortcuts the path with the same radius, fits a minimum-snap trajectory
// within the vehicle's limits whose every sample keeps the radius (or, when the path is one
// straight segment, the thrust/tilt envelope profile along it), and hands the controller that
// trajectory (optionally on a terminal time warp that glides onto the goal instead of braking
// hard at the end); if no trajectory can be made it falls back to flying the verified path waypoint
// by waypoint, and if no path exists it returns nothing (the vehicle holds). Never a colliding leg.
//
// `classic` is the seed report's flight, kept as the baseline to beat: its planner
// (plan::ClassicPlanner — greedy 26-neighbour walk with a fixed 2-voxel block, collinear removal,
// start–goal ray) and its nodes handed to the controller one by one as position steps, switching
// when the estimate is within MissionConfig::waypoint_switch_radius_m. It has no safety radius of
// its own and no trajectory: whatever it hits is the finding.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mavnav/core/vehicle.hpp"
#include "mavnav/map/distance_field.hpp"
#include "mavnav/plan/classic.hpp"
#include "mavnav/plan/planner.hpp"
#include "mavnav/sim/mission.hpp"
#include "mavnav/traj/min_snap.hpp"
#include "mavnav/traj/straight_leg.hpp"
#include "mavnav/traj/trajectory.hpp"

namespace mavnav::pipeline {

struct PipelineOptions {
  std::string planner = "astar";
  double radius_m = 0.5;       // the Firefly's 0.33 m plus margin
  double snap_m = 1.0;         // an estimate inside the margin is moved out this far at most
  double max_speed_m_s = 2.0;  // trajectory limits
  double max_acceleration_m_s2 = 2.0;
  double plan_budget_ms = 5000.0;
  // Deterministic budget: wall time alone would let machine load change a flight.
  std::int64_t max_expansions = 50'000'000;
  double preferred_extra_clearance_m = 0.3;  // see plan_with_preferred_clearance
  // The radius policy (plan_with_radius_policy): when no path keeps radius_m, the radius steps
  // down by radius_step_m to the vehicle's collision radius plus minimum_radius_margin_m (0.45 m
  // for the Firefly: above the emergency stop's 0.43 m trigger, so a narrow leg is not stopped by
  // its own plan). A leg that fails even there is refused, with the reason.
  double minimum_radius_margin_m = 0.12;
  double radius_step_m = 0.05;
  // The controller is handed the trajectory's acceleration this far ahead of its position and
  // velocity: a feed-forward lead for the attitude loop and rotor lag, which otherwise leave
  // the vehicle still tilted when the trajectory stops (it then falls back out of the settling
  // ball). 0 = no lead.
  double acceleration_lead_s = 0.0;
  // Terminal time warp: the trajectory is flown on a clock σ(t) with dσ/dt = tanh((T − σ)/U), U
  // this constant — real time while far from the end T, then an exponential approach. The min-snap
  // end (distance ∝ (T − σ)⁴) becomes a glide onto the goal with time constant U/4: the vehicle
  // enters the 0.1 m settling ball still moving, but with little braking (tilt) left to undo
  // inside it, where the judge counts the angular rate. Same path, so the clearance holds. 0 = off.
  double terminal_time_constant_s = 0.0;
  // traj::TrajectoryOptions::max_segment_length_m: longer pieces leave the minimum-snap solve
  // more freedom than the speed profile's 1 m pieces (a 21.5 m t4.1 leg: 4.3 s to settle with 6 m
  // against 5.4 s with 1 m); the clearance re-solves still pull it back onto the path.
  double max_segment_length_m = 1.0;
  // traj::TrajectoryOptions' work bounds (clearance re-solves, time-allocation iterations): the
  // live-map flights replan at sensor rate and lower them.
  int trajectory_max_resolves = 40;
  int trajectory_time_allocation_iterations = 60;
  // The trajectory's own tilt and body-rate limits (they replace vehicle.max_tilt_rad and
  // vehicle.max_body_rate_rad_s for the fit) and the share of the rotors' maximum thrust it may
  // plan with; the rest is the controller's margin for tracking, drag and rotor lag.
  double trajectory_max_tilt_rad = 0.7853981633974483;
  double trajectory_max_body_rate_rad_s = 3.0;
  double thrust_limit_fraction = 1.0;
  // A path that is one straight segment (open space: start and goal see each other) is flown on
  // traj::straight_leg_trajectory — the thrust/tilt envelope along the segment held, not minimum
  // snap — with the limits of `straight_leg` (its radius and vehicle are this pipeline's);
  // false: minimum snap for every path.
  bool straight_legs = false;
  traj::StraightLegOptions straight_leg;
  // Terminal warp time constant of these legs (terminal_time_constant_s for minimum snap).
  double straight_terminal_time_constant_s = 0.5;
  VehicleParams vehicle;
};

// The clock of PipelineOptions::terminal_time_constant_s: σ(t) from 0 to the trajectory's duration
// T, dσ/dt = tanh((T − σ)/U), in closed form. U = 0: σ = t.
class TerminalWarp {
 public:
  // Throws mavnav::Error(kBadInput) on a negative or non-finite duration or time constant.
  TerminalWarp(double duration_s, double time_constant_s);
  [[nodiscard]] bool enabled() const { return time_constant_s_ > 0.0 && duration_s_ > 0.0; }
  // Time after which the warped reference holds the trajectory's end (≥ T).
  [[nodiscard]] double duration_s() const { return warped_duration_s_; }
  [[nodiscard]] double clock(double t_s) const;
  // The trajectory's setpoint at σ(t), derivatives by the chain rule (velocity σ'·v, acceleration
  // σ'²·a + σ''·v, jerk σ'³·j + 3σ'σ''·a + σ'''·v).
  [[nodiscard]] sim::Setpoint setpoint(const traj::Trajectory& trajectory, double t_s) const;

 private:
  static double log_sinh(double x);
  double duration_s_;
  double time_constant_s_;
  double warped_duration_s_ = 0.0;
};

class MavnavPipeline : public sim::LegPlanner {
 public:
  // `field` (the planning field) must outlive the pipeline.
  MavnavPipeline(const map::DistanceField& field, PipelineOptions options);
  std::optional<sim::Leg> plan_leg(const Eigen::Vector3d& from_estimate, const Eigen::Vector3d& to,
                                   double t_now_s) override;
  // What the last call did, for reports: "trajectory", "waypoints" or the failure reason (with
  // the radius when the policy fell back below radius_m).
  [[nodiscard]] const std::string& last_outcome() const { return last_outcome_; }
  [[nodiscard]] std::string outcome() const override { return last_outcome_; }
  // The verified path the last successful call fitted its trajectory to (start first); empty
  // after a failed call.
  [[nodiscard]] const std::vector<Eigen::Vector3d>& last_path() const { return last_path_; }

 private:
  const map::DistanceField& field_;
  PipelineOptions options_;
  std::unique_ptr<plan::Planner> planner_;
  // A second seed of the taut refinement (theta, unless `planner` is theta): see plan_leg.
  std::unique_ptr<plan::Planner> any_angle_;
  std::string last_outcome_;
  std::vector<Eigen::Vector3d> last_path_;
};

struct ClassicPipelineOptions {
  plan::ClassicOptions planner;      // the report's final version: ray, collinear removal, 5×5×5
  double plan_budget_ms = 60'000.0;  // wall-time backstop; the expansion budget decides
  std::int64_t max_expansions = 2'000'000;
};

class ClassicPipeline : public sim::LegPlanner {
 public:
  // `field` (the planning field) must outlive the pipeline.
  explicit ClassicPipeline(const map::DistanceField& field, ClassicPipelineOptions options = {});
  // The planned nodes after the start, as a waypoint-mode leg; nullopt when the report's planner
  // finds nothing (a greedy dead end, or an endpoint in blocked space).
  std::optional<sim::Leg> plan_leg(const Eigen::Vector3d& from_estimate, const Eigen::Vector3d& to,
                                   double t_now_s) override;
  [[nodiscard]] const std::string& last_outcome() const { return last_outcome_; }
  [[nodiscard]] std::string outcome() const override { return last_outcome_; }

 private:
  const map::DistanceField& field_;
  ClassicPipelineOptions options_;
  plan::ClassicPlanner planner_;
  std::string last_outcome_;
};

// Plans at radius + `extra_m` first — a path with room for a trajectory to round its corners —
// and at the request's own radius when that finds nothing. The result always keeps the request's
// radius; `used_radius_m` says which one the path was planned with.
plan::PlanResult plan_with_preferred_clearance(plan::Planner& planner,
                                               const map::DistanceField& field,
                                               const plan::PlanRequest& request, double extra_m,
                                               double* used_radius_m = nullptr);

// The radius ladder of a leg: request.radius_m + extra_m first (plan_with_preferred_clearance),
// then request.radius_m, then request.radius_m − k·step_m down to minimum_m (at least one step
// below the nominal radius reaches minimum_m exactly). The first radius that plans wins:
// `radius_m` is what the path keeps (the nominal radius for a roomy plan), `tried_m` the radii
// planned at. When none plans, `result` is the last failure, its reason naming the minimum.
struct RadiusChoice {
  plan::PlanResult result;
  double radius_m = 0.0;          // the radius the path keeps
  double planned_radius_m = 0.0;  // the radius it was planned with (radius_m + extra when roomy)
  std::vector<double> tried_m;
};
// Throws mavnav::Error(kBadInput) unless 0 < minimum_m ≤ request.radius_m and step_m > 0.
RadiusChoice plan_with_radius_policy(plan::Planner& planner, const map::DistanceField& field,
                                     const plan::PlanRequest& request, double extra_m,
                                     double minimum_m, double step_m);

// A known-empty world for the tasks without a map (t4.1, t4.2): free space over the box spanned by
// the mission's points plus `margin_m`, with the ground layer z ∈ [0, res) occupied.
map::VoxelGrid empty_world(const sim::Mission& mission, double resolution_m = 0.25,
                           double margin_m = 6.0);

}  // namespace mavnav::pipeline
