#include "mavnav/pipeline/pipelines.hpp"

#include <algorithm>
#include <cmath>

#include "mavnav/core/error.hpp"
#include "mavnav/path/simplify.hpp"
#include "mavnav/path/taut.hpp"
#include "mavnav/traj/min_snap.hpp"
#include "mavnav/traj/straight_leg.hpp"

namespace mavnav::pipeline {

TerminalWarp::TerminalWarp(double duration_s, double time_constant_s)
    : duration_s_(duration_s), time_constant_s_(time_constant_s) {
  if (!(duration_s >= 0.0) || !std::isfinite(duration_s) || !(time_constant_s >= 0.0) ||
      !std::isfinite(time_constant_s)) {
    throw Error(ErrorKind::kBadInput,
                "terminal warp: duration and time constant must be finite, ≥ 0");
  }
  if (!enabled()) {
    warped_duration_s_ = duration_s;
    return;
  }
  // u = T − σ solves du/dt = −tanh(u/U): sinh(u/U) = sinh(T/U)·e^(−t/U). The reference holds its
  // end once u < 1 µs (the remaining distance ∝ u⁴ is then far below a nanometre).
  constexpr double kResidual = 1e-6;
  warped_duration_s_ = time_constant_s * (log_sinh(duration_s / time_constant_s) -
                                          std::log(std::sinh(kResidual / time_constant_s)));
}

double TerminalWarp::log_sinh(double x) {
  // log(sinh x) without overflow for large x.
  return x > 20.0 ? x - std::log(2.0) : std::log(std::sinh(x));
}

double TerminalWarp::clock(double t_s) const {
  if (!enabled()) return std::clamp(t_s, 0.0, duration_s_);
  const double u_over_c = duration_s_ / time_constant_s_;
  const double log_s = log_sinh(u_over_c) - std::max(t_s, 0.0) / time_constant_s_;
  // asinh(e^l) = l + log(1 + √(1 + e^(−2l))) for large l, which does not overflow.
  const double x = log_s > 20.0 ? log_s + std::log(1.0 + std::sqrt(1.0 + std::exp(-2.0 * log_s)))
                                : std::asinh(std::exp(log_s));
  return std::clamp(duration_s_ - time_constant_s_ * x, 0.0, duration_s_);
}

sim::Setpoint TerminalWarp::setpoint(const traj::Trajectory& trajectory, double t_s) const {
  const double sigma = clock(std::min(t_s, warped_duration_s_));
  const traj::TrajectorySample s = trajectory.sample(sigma);
  // σ' = tanh x, σ'' = −sech²x·tanh x/U, σ''' = tanh x·(sech⁴x − 2·sech²x·tanh²x)/U²,
  // x = (T − σ)/U.
  const double x = (duration_s_ - sigma) / time_constant_s_;
  const double d1 = std::tanh(x);
  const double sech2 = 1.0 - d1 * d1;
  const double d2 = -sech2 * d1 / time_constant_s_;
  const double d3 =
      d1 * (sech2 * sech2 - 2.0 * sech2 * d1 * d1) / (time_constant_s_ * time_constant_s_);
  sim::Setpoint sp;
  sp.position = s.position;
  sp.velocity = d1 * s.velocity;
  sp.acceleration = d1 * d1 * s.acceleration + d2 * s.velocity;
  sp.jerk = d1 * d1 * d1 * s.jerk + 3.0 * d1 * d2 * s.acceleration + d3 * s.velocity;
  sp.yaw_rad = s.yaw_rad;
  sp.yaw_rate_rad_s = d1 * s.yaw_rate_rad_s;
  return sp;
}

MavnavPipeline::MavnavPipeline(const map::DistanceField& field, PipelineOptions options)
    : field_(field),
      options_(std::move(options)),
      planner_(plan::make_planner(options_.planner, field)) {
  if (!planner_) throw Error(ErrorKind::kBadInput, "unknown planner '" + options_.planner + "'");
  if (options_.planner != "theta") any_angle_ = plan::make_planner("theta", field);
}

std::optional<sim::Leg> MavnavPipeline::plan_leg(const Eigen::Vector3d& from_estimate,
                                                 const Eigen::Vector3d& to, double /*t_now_s*/) {
  plan::PlanRequest request;
  request.start = from_estimate;
  request.goal = to;
  request.radius_m = options_.radius_m;
  request.unknown = field_.policy();
  request.snap_distance_m = options_.snap_m;
  request.budget.time_ms = options_.plan_budget_ms;
  request.budget.max_expansions = options_.max_expansions;
  const double minimum_radius_m = std::min(
      options_.radius_m, options_.vehicle.collision_radius_m + options_.minimum_radius_margin_m);
  const RadiusChoice choice =
      plan_with_radius_policy(*planner_, field_, request, options_.preferred_extra_clearance_m,
                              minimum_radius_m, options_.radius_step_m);
  const plan::PlanResult& planned = choice.result;
  last_path_.clear();
  if (planned.status != plan::PlanStatus::kOk) {
    last_outcome_ = std::string(plan::to_string(planned.status)) + ": " + planned.reason;
    return std::nullopt;
  }
  const double radius_m = choice.radius_m;
  const std::string radius_note = radius_m < options_.radius_m
                                      ? " (radius " + std::to_string(radius_m).substr(0, 4) +
                                            " m, below the preferred " +
                                            std::to_string(options_.radius_m).substr(0, 4) + " m)"
                                      : "";
  // Shortcut at r, then taut at the radius the path was planned with: pulled to r itself, a taut
  // path leaves the trajectory no room and min-snap re-solves for minutes.
  // Refinement is local (never to the other side of an obstacle), so the any-angle search's path,
  // which may run in another corridor, is refined too at the same planned radius, and the shorter
  // taut path is flown (as pipeline::plan_route does).
  const auto refine = [&](const path::Path& planned_path) {
    return path::tauten(path::shortcut(planned_path, field_, radius_m), field_,
                        choice.planned_radius_m)
        .path;
  };
  path::Path route = refine(planned.waypoints);
  if (any_angle_ && route.size() > 2) {  // a straight leg is already the shortest
    plan::PlanRequest seed = request;
    seed.radius_m = choice.planned_radius_m;
    if (choice.planned_radius_m > radius_m) {
      seed.snap_distance_m =
          std::max(request.snap_distance_m, 2.0 * (choice.planned_radius_m - radius_m));
    }
    const plan::PlanResult other = any_angle_->plan(seed);
    if (other.status == plan::PlanStatus::kOk &&
        path::verify(other.waypoints, request.start, request.goal, field_, radius_m,
                     request.snap_distance_m)
            .empty()) {
      path::Path candidate = refine(other.waypoints);
      if (plan::path_length(candidate) < plan::path_length(route)) route = std::move(candidate);
    }
  }
  last_path_ = route;
  traj::TrajectoryOptions t;
  t.max_speed_m_s = options_.max_speed_m_s;
  t.max_acceleration_m_s2 = options_.max_acceleration_m_s2;
  t.clearance_radius_m = radius_m;
  t.vehicle = options_.vehicle;
  t.vehicle.max_tilt_rad = options_.trajectory_max_tilt_rad;
  t.vehicle.max_body_rate_rad_s = options_.trajectory_max_body_rate_rad_s;
  t.thrust_limit_fraction = options_.thrust_limit_fraction;
  t.max_segment_length_m = options_.max_segment_length_m;
  t.max_resolves = options_.trajectory_max_resolves;
  t.time_allocation_iterations = options_.trajectory_time_allocation_iterations;
  traj::TrajectoryResult fitted;
  double warp_time_constant_s = options_.terminal_time_constant_s;
  bool envelope_leg = false;  // flown on the envelope profile: a slow glide, hover gains at its end
  if (options_.straight_legs && route.size() == 2) {
    traj::StraightLegOptions straight = options_.straight_leg;
    straight.clearance_radius_m = radius_m;
    straight.vehicle = options_.vehicle;
    fitted = traj::straight_leg_trajectory(route[0], route[1], &field_, straight);
    envelope_leg = fitted.ok();
    if (fitted.ok() && warp_time_constant_s > 0.0) {
      warp_time_constant_s = options_.straight_terminal_time_constant_s;
    }
  }
  if (!fitted.ok()) fitted = traj::generate_trajectory(route, &field_, t);
  sim::Leg leg;
  if (fitted.ok()) {
    auto trajectory = std::make_shared<const traj::Trajectory>(std::move(fitted.trajectory));
    leg.mode = sim::Leg::Mode::kTrajectory;
    const TerminalWarp warp(trajectory->duration(), warp_time_constant_s);
    leg.duration_s = warp.duration_s();
    const double lead = options_.acceleration_lead_s;
    leg.reference = [trajectory, lead, warp, envelope_leg](double t_s) {
      if (warp.enabled()) {
        sim::Setpoint warped = warp.setpoint(*trajectory, t_s);
        warped.soft_hover = envelope_leg ? 1.0 : 0.0;
        return warped;
      }
      const traj::TrajectorySample s = trajectory->sample(t_s);
      sim::Setpoint sp;
      sp.position = s.position;
      sp.velocity = s.velocity;
      if (lead > 0.0) {
        const traj::TrajectorySample ahead =
            trajectory->sample(std::min(t_s + lead, trajectory->duration()));
        sp.acceleration = ahead.acceleration;
        sp.jerk = ahead.jerk;
      } else {
        sp.acceleration = s.acceleration;
        sp.jerk = s.jerk;
      }
      sp.yaw_rad = s.yaw_rad;
      sp.yaw_rate_rad_s = s.yaw_rate_rad_s;
      sp.soft_hover = envelope_leg ? 1.0 : 0.0;
      return sp;
    };
    last_outcome_ = "trajectory" + radius_note;
  } else {
    // The path itself is verified; flying it node by node is slow but safe.
    leg.mode = sim::Leg::Mode::kWaypoints;
    leg.waypoints.assign(route.begin() + 1, route.end());
    last_outcome_ = "waypoints (" + fitted.reason + ")" + radius_note;
  }
  return leg;
}

ClassicPipeline::ClassicPipeline(const map::DistanceField& field, ClassicPipelineOptions options)
    : field_(field), options_(options), planner_(field, options.planner) {}

std::optional<sim::Leg> ClassicPipeline::plan_leg(const Eigen::Vector3d& from_estimate,
                                                  const Eigen::Vector3d& to, double /*t_now_s*/) {
  plan::PlanRequest request;
  request.start = from_estimate;
  request.goal = to;
  request.radius_m = 0.0;  // the method's margin is its block, not a radius
  request.unknown = field_.policy();
  request.budget.time_ms = options_.plan_budget_ms;
  request.budget.max_expansions = options_.max_expansions;
  const plan::PlanResult planned = planner_.plan(request);
  if (planned.status != plan::PlanStatus::kOk) {
    last_outcome_ = std::string(plan::to_string(planned.status)) + ": " + planned.reason;
    return std::nullopt;
  }
  sim::Leg leg;
  leg.mode = sim::Leg::Mode::kWaypoints;
  leg.waypoints.assign(planned.waypoints.begin() + 1, planned.waypoints.end());
  if (leg.waypoints.empty()) leg.waypoints.push_back(to);
  last_outcome_ = "waypoints (" + std::to_string(leg.waypoints.size()) + ")";
  return leg;
}

plan::PlanResult plan_with_preferred_clearance(plan::Planner& planner,
                                               const map::DistanceField& field,
                                               const plan::PlanRequest& request, double extra_m,
                                               double* used_radius_m) {
  if (extra_m > 0.0) {
    // Start and goal may sit closer to obstacles than the roomier radius (a waypoint 1 m above the
    // ground): they are snapped to the roomy space, and the joining segments must keep the real
    // radius (or be the request's own snap legs), or the roomy plan is dropped.
    plan::PlanRequest roomy = request;
    roomy.radius_m = request.radius_m + extra_m;
    roomy.snap_distance_m = std::max(request.snap_distance_m, 2.0 * extra_m);
    plan::PlanResult r = planner.plan(roomy);
    if (r.status == plan::PlanStatus::kOk &&
        path::verify(r.waypoints, request.start, request.goal, field, request.radius_m,
                     request.snap_distance_m)
            .empty()) {
      if (used_radius_m != nullptr) *used_radius_m = roomy.radius_m;
      return r;
    }
  }
  if (used_radius_m != nullptr) *used_radius_m = request.radius_m;
  return planner.plan(request);
}

RadiusChoice plan_with_radius_policy(plan::Planner& planner, const map::DistanceField& field,
                                     const plan::PlanRequest& request, double extra_m,
                                     double minimum_m, double step_m) {
  if (!(minimum_m > 0.0) || !(minimum_m <= request.radius_m) || !(step_m > 0.0) ||
      !std::isfinite(step_m)) {
    throw Error(ErrorKind::kBadInput,
                "radius policy: needs 0 < minimum ≤ the nominal radius and a positive step");
  }
  RadiusChoice choice;
  double used = request.radius_m;
  choice.result = plan_with_preferred_clearance(planner, field, request, extra_m, &used);
  choice.planned_radius_m = used;
  if (extra_m > 0.0) choice.tried_m.push_back(request.radius_m + extra_m);
  choice.tried_m.push_back(request.radius_m);
  choice.radius_m = request.radius_m;
  // A search that found nothing, or a start or goal without room for this radius, may succeed
  // with less room; an exhausted budget would only fail again.
  const auto worth_retrying = [](plan::PlanStatus s) {
    return s == plan::PlanStatus::kNoPath || s == plan::PlanStatus::kInvalidQuery;
  };
  for (int k = 1; worth_retrying(choice.result.status); ++k) {
    const double radius = std::max(minimum_m, request.radius_m - k * step_m);
    if (radius >= choice.radius_m) break;  // the minimum was already tried
    plan::PlanRequest smaller = request;
    smaller.radius_m = radius;
    choice.result = planner.plan(smaller);
    choice.radius_m = radius;
    choice.planned_radius_m = radius;
    choice.tried_m.push_back(radius);
  }
  if (choice.result.status != plan::PlanStatus::kOk && choice.radius_m <= minimum_m) {
    choice.result.reason = "unreachable even at the minimum radius " +
                           std::to_string(minimum_m).substr(0, 4) + " m (" + choice.result.reason +
                           ")";
  }
  return choice;
}

map::VoxelGrid empty_world(const sim::Mission& mission, double resolution_m, double margin_m) {
  Eigen::Vector3d lo = mission.start_position;
  Eigen::Vector3d hi = mission.start_position;
  for (const auto& w : mission.waypoints) {
    lo = lo.cwiseMin(w.position);
    hi = hi.cwiseMax(w.position);
  }
  lo.head<2>().array() -= margin_m;
  hi.array() += margin_m;
  lo.z() = 0.0;
  const auto snap_down = [&](double x) { return std::floor(x / resolution_m) * resolution_m; };
  const Eigen::Vector3d origin(snap_down(lo.x()), snap_down(lo.y()), 0.0);
  const map::Index3 size(((hi - origin) / resolution_m).array().ceil().cast<int>());
  map::VoxelGrid grid(size, resolution_m, origin, map::VoxelState::kFree);
  for (int y = 0; y < size.y(); ++y) {
    for (int x = 0; x < size.x(); ++x)
      grid.set_state(map::Index3(x, y, 0), map::VoxelState::kOccupied);
  }
  return grid;
}

}  // namespace mavnav::pipeline
