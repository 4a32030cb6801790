// Routes: the one composition of a planning query — plan, simplify, push away from walls, verify,
// measure, and optionally fit a minimum-snap trajectory — that every front end calls: `mavnav
// plan`, the ROS planner node and the Python binding. A front end parses its own arguments into
// RouteOptions, calls plan_route and prints or publishes to_json(route); it never restates the
// chain.
//
// With taut refinement (the default) the route is the shortest proven path of several searches:
// the planner's path and the path of each `also_refine` planner (default: the any-angle `theta`)
// are each shortcut and pulled taut, and the shortest wins. Refinement is local — it never moves
// a path to the other side of an obstacle — so a second seed in another corridor is what makes
// the answer no longer than either search's own path (astar + shortcut, theta).
//
// Frames and units: the world frame of the map, metres, seconds. A route reported ok has been
// verified start to goal at `radius_m` by path::verify, whatever the planner or the snapping did.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "mavnav/core/vehicle.hpp"
#include "mavnav/map/distance_field.hpp"
#include "mavnav/path/simplify.hpp"
#include "mavnav/plan/planner.hpp"
#include "mavnav/traj/min_snap.hpp"

namespace mavnav::pipeline {

// Everything a query can ask for; the defaults are `mavnav plan`'s.
struct RouteOptions {
  std::string planner = "astar";
  plan::PlannerParams params;  // the planner's named parameters (--param NAME=VALUE)
  double radius_m = 0.5;       // clearance every point of the path keeps
  double budget_ms = 10'000.0;
  std::int64_t max_expansions = std::numeric_limits<std::int64_t>::max();
  double snap_m = 0.0;  // a blocked start/goal may be moved this far to traversable space
  std::uint64_t seed = 1;
  path::Simplification simplification = path::Simplification::kTaut;
  // With kTaut: further planners answering the same query (the budget the first search left),
  // their paths refined too; the shortest proven path is the route. A name equal to `planner`
  // is skipped; empty: the planner's path alone. They run only when the planner answered ok
  // (they refine an answer, never replace a failed one) and the start does not see the goal.
  std::vector<std::string> also_refine = {"theta"};
  double push_away_m = 0.0;  // preferred clearance of path::push_away; 0: off
  double push_max_lengthening = path::PushAwayOptions{}.max_lengthening;
  bool trajectory = false;
  double prefer_extra_m = 0.3;  // with a trajectory: first plan at radius + this (room for corners)
  double max_speed_m_s = 2.0;
  double max_acceleration_m_s2 = 2.0;
  double rate_hz = 100.0;  // setpoint sampling of the trajectory
  VehicleParams vehicle;
};

// What post-processing did to the planner's path (present when the plan is ok).
struct PathReport {
  double raw_length_m = 0.0;
  int raw_waypoints = 0;
  double simplify_ms = 0.0;  // all post-processing: refine, push away, verify, measure
  double refine_ms = 0.0;    // of which the simplification (shortcut + taut) of every seed
  double mean_clearance_m = 0.0;
  double total_turn_rad = 0.0;
  int waypoint_count = 0;
  double planned_radius_m =
      0.0;  // radius the planner was asked for (radius + prefer_extra or radius)
  int push_moves = 0;
  // The planner whose refined path is the route (the planner, or one of also_refine).
  std::string refined_from;
  // Every search that seeded the refinement, in order (the planner first): its status and, when
  // ok, its raw and refined lengths.
  struct Seed {
    std::string planner;
    plan::PlanStatus status = plan::PlanStatus::kInvalidQuery;
    double plan_ms = 0.0;
    std::int64_t expanded = 0;
    double raw_length_m = 0.0;
    double refined_length_m = 0.0;
  };
  std::vector<Seed> seeds;
};

struct Route {
  std::string planner;
  double radius_m = 0.0;
  path::Simplification simplification = path::Simplification::kShortcut;
  double push_away_m = 0.0;
  double push_max_lengthening = 0.0;
  plan::PlanResult plan;  // status, reason, final waypoints, their length and proven clearance
  std::optional<PathReport> path;
  std::optional<traj::TrajectoryResult> trajectory;  // when asked for and the plan is ok
  // The plan is ok and, when a trajectory was asked for, so is the trajectory.
  [[nodiscard]] bool ok() const;
};

// The also_refine planners of many queries on one map, made on first use and kept (their search
// workspaces and per-radius preparation are reused, as for the main planner).
class RefinePlanners {
 public:
  // `field` must outlive this.
  explicit RefinePlanners(const map::DistanceField& field) : field_(field) {}
  plan::Planner& get(const std::string& name);

 private:
  const map::DistanceField& field_;
  std::map<std::string, std::unique_ptr<plan::Planner>> planners_;
};

// Checks the options (throws mavnav::Error(kBadInput) naming the option), makes the planner with
// plan::make_planner and answers the query.
Route plan_route(const map::DistanceField& field, const Eigen::Vector3d& start,
                 const Eigen::Vector3d& goal, const RouteOptions& options);

// The same with a planner made by plan::make_planner(options.planner, field, options.params) and
// kept by the caller, so that many queries on one map reuse its workspace; `refine_planners`
// (optional, over the same field) keeps the also_refine planners too — without it they are made
// for this query alone.
Route plan_route(plan::Planner& planner, const map::DistanceField& field,
                 const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                 const RouteOptions& options, RefinePlanners* refine_planners = nullptr);

// Throws mavnav::Error(kBadInput) naming the first option out of range.
void validate(const RouteOptions& options);

// The document `mavnav plan --json` prints: status, planner, radius_m, reason (when not ok),
// length_m, min_clearance_m, waypoints, stats, path{…} (when ok), trajectory{…} (when fitted).
nlohmann::json to_json(const Route& route);

}  // namespace mavnav::pipeline
