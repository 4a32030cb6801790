#include "mavnav/pipeline/pipelines.hpp"

#include <cmath>

#include "mavnav/core/error.hpp"
#include "mavnav/path/simplify.hpp"
#include "mavnav/traj/min_snap.hpp"

namespace mavnav::pipeline {

MavnavPipeline::MavnavPipeline(const map::DistanceField& field, PipelineOptions options)
    : field_(field),
      options_(std::move(options)),
      planner_(plan::make_planner(options_.planner, field)) {
  if (!planner_) throw Error(ErrorKind::kBadInput, "unknown planner '" + options_.planner + "'");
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
  const plan::PlanResult planned = plan_with_preferred_clearance(
      *planner_, field_, request, options_.preferred_extra_clearance_m);
  if (planned.status != plan::PlanStatus::kOk) {
    last_outcome_ = std::string(plan::to_string(planned.status)) + ": " + planned.reason;
    return std::nullopt;
  }
  const path::Path route = path::shortcut(planned.waypoints, field_, options_.radius_m);
  traj::TrajectoryOptions t;
  t.max_speed_m_s = options_.max_speed_m_s;
  t.max_acceleration_m_s2 = options_.max_acceleration_m_s2;
  t.clearance_radius_m = options_.radius_m;
  t.vehicle = options_.vehicle;
  traj::TrajectoryResult fitted = traj::generate_trajectory(route, &field_, t);
  sim::Leg leg;
  if (fitted.ok()) {
    auto trajectory = std::make_shared<const traj::Trajectory>(std::move(fitted.trajectory));
    leg.mode = sim::Leg::Mode::kTrajectory;
    leg.duration_s = trajectory->duration();
    const double lead = options_.acceleration_lead_s;
    leg.reference = [trajectory, lead](double t_s) {
      const traj::TrajectorySample s = trajectory->sample(t_s);
      sim::Setpoint sp;
      sp.position = s.position;
      sp.velocity = s.velocity;
      sp.acceleration =
          lead > 0.0 ? trajectory->sample(std::min(t_s + lead, trajectory->duration())).acceleration
                     : s.acceleration;
      sp.yaw_rad = s.yaw_rad;
      sp.yaw_rate_rad_s = s.yaw_rate_rad_s;
      return sp;
    };
    last_outcome_ = "trajectory";
  } else {
    // The path itself is verified; flying it node by node is slow but safe.
    leg.mode = sim::Leg::Mode::kWaypoints;
    leg.waypoints.assign(route.begin() + 1, route.end());
    last_outcome_ = "waypoints (" + fitted.reason + ")";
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
    // radius, or the roomy plan is dropped.
    plan::PlanRequest roomy = request;
    roomy.radius_m = request.radius_m + extra_m;
    roomy.snap_distance_m = std::max(request.snap_distance_m, 2.0 * extra_m);
    plan::PlanResult r = planner.plan(roomy);
    if (r.status == plan::PlanStatus::kOk &&
        (request.snap_distance_m > 0.0 ||
         path::verify(r.waypoints, request.start, request.goal, field, request.radius_m).empty())) {
      if (used_radius_m != nullptr) *used_radius_m = roomy.radius_m;
      return r;
    }
  }
  if (used_radius_m != nullptr) *used_radius_m = request.radius_m;
  return planner.plan(request);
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
