// The one planning composition behind `mavnav plan`, the ROS planner node and the Python binding.
#include "mavnav/pipeline/route.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <vector>

#include "mavnav/core/error.hpp"
#include "mavnav/pipeline/pipelines.hpp"

namespace mavnav::pipeline {
namespace {

// JSON numbers cannot be infinite: unbounded clearances are written as null.
nlohmann::json route_number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

void require_positive(double value, const char* option) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw Error(ErrorKind::kBadInput, std::string(option) + ": must be a positive number");
  }
}

}  // namespace

bool Route::ok() const {
  return plan.status == plan::PlanStatus::kOk && (!trajectory || trajectory->ok());
}

void validate(const RouteOptions& options) {
  const std::vector<std::string> names = plan::planner_names();
  if (std::find(names.begin(), names.end(), options.planner) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : "|") + n;
    throw Error(ErrorKind::kBadInput,
                "planner: unknown planner '" + options.planner + "' (" + list + ")");
  }
  if (!std::isfinite(options.radius_m) || options.radius_m < 0.0) {
    throw Error(ErrorKind::kBadInput, "radius: must be a finite number >= 0");
  }
  if (!std::isfinite(options.push_away_m) || options.push_away_m < 0.0 ||
      (options.push_away_m > 0.0 && options.push_away_m <= options.radius_m)) {
    throw Error(ErrorKind::kBadInput,
                "push-away: the preferred clearance must be a number above the radius");
  }
  if (!std::isfinite(options.push_max_lengthening) || options.push_max_lengthening < 0.0) {
    throw Error(ErrorKind::kBadInput, "push-max-lengthen: must be a finite number >= 0");
  }
  for (const std::string& name : options.also_refine) {
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      throw Error(ErrorKind::kBadInput, "also-refine: unknown planner '" + name + "'");
    }
  }
  require_positive(options.budget_ms, "budget-ms");
  if (!std::isfinite(options.snap_m) || options.snap_m < 0.0) {
    throw Error(ErrorKind::kBadInput, "snap: must be a finite number >= 0");
  }
  if (!std::isfinite(options.prefer_extra_m) || options.prefer_extra_m < 0.0) {
    throw Error(ErrorKind::kBadInput, "prefer-extra: must be a finite number >= 0");
  }
  require_positive(options.max_speed_m_s, "vmax");
  require_positive(options.max_acceleration_m_s2, "amax");
  require_positive(options.rate_hz, "rate");
}

Route plan_route(const map::DistanceField& field, const Eigen::Vector3d& start,
                 const Eigen::Vector3d& goal, const RouteOptions& options) {
  validate(options);
  const auto planner = plan::make_planner(options.planner, field, options.params);
  return plan_route(*planner, field, start, goal, options);
}

plan::Planner& RefinePlanners::get(const std::string& name) {
  std::unique_ptr<plan::Planner>& kept = planners_[name];
  if (!kept) {
    kept = plan::make_planner(name, field_);
    if (!kept) throw Error(ErrorKind::kBadInput, "also-refine: unknown planner '" + name + "'");
  }
  return *kept;
}

namespace {

// A seed search at the radius the main search planned with: a roomier radius than the request's
// is planned as plan_with_preferred_clearance plans it (ends snapped into the roomy space, the
// joining legs verified at the request's radius), so every candidate has the same room.
plan::PlanResult plan_seed_at(plan::Planner& planner, const map::DistanceField& field,
                              const plan::PlanRequest& request, double planned_radius_m) {
  if (planned_radius_m <= request.radius_m) return planner.plan(request);
  plan::PlanRequest roomy = request;
  const double extra = planned_radius_m - request.radius_m;
  roomy.radius_m = planned_radius_m;
  roomy.snap_distance_m = std::max(request.snap_distance_m, 2.0 * extra);
  plan::PlanResult r = planner.plan(roomy);
  if (r.status == plan::PlanStatus::kOk &&
      !path::verify(r.waypoints, request.start, request.goal, field, request.radius_m,
                    request.snap_distance_m)
           .empty()) {
    r.status = plan::PlanStatus::kNoPath;
    r.reason = "the roomy path's end legs do not keep the radius";
    r.waypoints.clear();
  }
  return r;
}

double elapsed_ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since)
      .count();
}

}  // namespace

Route plan_route(plan::Planner& planner, const map::DistanceField& field,
                 const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                 const RouteOptions& options, RefinePlanners* refine_planners) {
  validate(options);
  Route route;
  route.planner = options.planner;
  route.radius_m = options.radius_m;
  route.simplification = options.simplification;
  route.push_away_m = options.push_away_m;
  route.push_max_lengthening = options.push_max_lengthening;

  plan::PlanRequest request;
  request.start = start;
  request.goal = goal;
  request.radius_m = options.radius_m;
  request.unknown = field.policy();
  request.budget.time_ms = options.budget_ms;
  request.budget.max_expansions = options.max_expansions;
  request.snap_distance_m = options.snap_m;
  request.seed = options.seed;
  const auto searches_started = std::chrono::steady_clock::now();
  // With a trajectory to fit, prefer a path with room for its rounded corners.
  double planned_radius = options.radius_m;
  std::vector<plan::PlanResult> answers;
  std::vector<std::string> names{options.planner};
  answers.push_back(options.trajectory
                        ? plan_with_preferred_clearance(planner, field, request,
                                                        options.prefer_extra_m, &planned_radius)
                        : planner.plan(request));
  // Seeds refine an answer, they do not replace a failed one: a planner that finds nothing (or
  // a path it must refuse) is reported as such. When the start sees the goal, shortcutting the
  // main path gives the straight segment: nothing is shorter, so no further search is run.
  const bool refine_seeds = options.simplification == path::Simplification::kTaut &&
                            answers.front().status == plan::PlanStatus::kOk &&
                            !field.segment_clear(start, goal, planned_radius);
  if (refine_seeds) {
    std::optional<RefinePlanners> own;
    for (const std::string& name : options.also_refine) {
      if (std::find(names.begin(), names.end(), name) != names.end()) continue;
      names.push_back(name);
      plan::PlanRequest seed_request = request;
      seed_request.budget.time_ms = options.budget_ms - elapsed_ms(searches_started);
      if (seed_request.budget.time_ms <= 0.0) {
        plan::PlanResult none;
        none.status = plan::PlanStatus::kBudgetExhausted;
        none.reason = "no time left of the route's budget";
        answers.push_back(std::move(none));
        continue;
      }
      if (refine_planners == nullptr) refine_planners = &own.emplace(field);
      answers.push_back(
          plan_seed_at(refine_planners->get(name), field, seed_request, planned_radius));
    }
  }

  const auto start_time = std::chrono::steady_clock::now();
  PathReport report;
  // Refine every answer; the shortest wins (the first on a tie: the main planner's).
  std::size_t best = answers.size();
  std::vector<Eigen::Vector3d> best_raw;
  for (std::size_t k = 0; k < answers.size(); ++k) {
    plan::PlanResult& a = answers[k];
    PathReport::Seed seed;
    seed.planner = names[k];
    seed.status = a.status;
    seed.plan_ms = a.stats.plan_ms;
    seed.expanded = a.stats.expanded;
    if (a.status == plan::PlanStatus::kOk) {
      seed.raw_length_m = plan::path_length(a.waypoints);
      std::vector<Eigen::Vector3d> raw = a.waypoints;
      a.waypoints = path::simplify(a.waypoints, options.simplification, field, planned_radius);
      seed.refined_length_m = plan::path_length(a.waypoints);
      if (best == answers.size() || seed.refined_length_m < report.seeds[best].refined_length_m) {
        best = k;
        best_raw = std::move(raw);
      }
    }
    report.seeds.push_back(seed);
  }
  report.refine_ms = elapsed_ms(start_time);
  if (best == answers.size()) {
    route.plan = std::move(answers.front());  // the main planner's failure and reason
    return route;
  }
  route.plan = std::move(answers[best]);
  report.refined_from = names[best];
  // The searches' cost, all of them.
  route.plan.stats.expanded = 0;
  route.plan.stats.plan_ms = 0.0;
  for (const PathReport::Seed& s : report.seeds) {
    route.plan.stats.expanded += s.expanded;
    route.plan.stats.plan_ms += s.plan_ms;
  }
  plan::PlanResult& result = route.plan;
  const path::PathMetrics raw = path::measure(best_raw, field);
  if (options.push_away_m > 0.0) {
    path::PushAwayOptions push;
    push.preferred_clearance_m = options.push_away_m;
    push.max_lengthening = options.push_max_lengthening;
    path::PushAwayResult pushed = path::push_away(result.waypoints, field, options.radius_m, push);
    result.waypoints = std::move(pushed.path);
    report.push_moves = pushed.moves;
  }
  // Never skipped: a route reported ok keeps its radius everywhere but on a snapped end leg.
  if (const std::string problem = path::verify(result.waypoints, start, goal, field,
                                               options.radius_m, request.snap_distance_m);
      !problem.empty()) {
    throw std::logic_error("simplified path failed verification: " + problem);
  }
  const path::PathMetrics simplified = path::measure(result.waypoints, field);
  result.length_m = simplified.length_m;
  result.min_clearance_m = simplified.min_clearance_m;
  report.raw_length_m = raw.length_m;
  report.raw_waypoints = raw.waypoints;
  report.simplify_ms = elapsed_ms(start_time);
  report.mean_clearance_m = simplified.mean_clearance_m;
  report.total_turn_rad = simplified.total_turn_rad;
  report.waypoint_count = simplified.waypoints;
  report.planned_radius_m = planned_radius;
  route.path = report;

  if (options.trajectory) {
    traj::TrajectoryOptions t;
    t.max_speed_m_s = options.max_speed_m_s;
    t.max_acceleration_m_s2 = options.max_acceleration_m_s2;
    t.sample_rate_hz = options.rate_hz;
    t.clearance_radius_m = options.radius_m;
    t.vehicle = options.vehicle;
    route.trajectory = traj::generate_trajectory(result.waypoints, &field, t);
  }
  return route;
}

nlohmann::json to_json(const Route& route) {
  const plan::PlanResult& r = route.plan;
  nlohmann::json out = {{"status", plan::to_string(r.status)},
                        {"planner", route.planner},
                        {"radius_m", route.radius_m}};
  if (r.status != plan::PlanStatus::kOk) out["reason"] = r.reason;
  out["length_m"] = r.length_m;
  out["min_clearance_m"] = route_number(r.min_clearance_m);
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : r.waypoints) points.push_back({p.x(), p.y(), p.z()});
  out["waypoints"] = points;
  out["stats"] = {{"expanded", r.stats.expanded}, {"plan_ms", r.stats.plan_ms}};
  if (route.path) {
    const PathReport& p = *route.path;
    out["path"] = {{"simplify", path::to_string(route.simplification)},
                   {"simplify_ms", p.simplify_ms},
                   {"raw_length_m", p.raw_length_m},
                   {"raw_waypoints", p.raw_waypoints},
                   {"mean_clearance_m", route_number(p.mean_clearance_m)},
                   {"total_turn_rad", p.total_turn_rad},
                   {"waypoint_count", p.waypoint_count},
                   {"planned_radius_m", p.planned_radius_m},
                   {"refined_from", p.refined_from}};
    nlohmann::json seeds = nlohmann::json::array();
    for (const PathReport::Seed& s : p.seeds) {
      nlohmann::json seed = {{"planner", s.planner},
                             {"status", plan::to_string(s.status)},
                             {"plan_ms", s.plan_ms},
                             {"expanded", s.expanded}};
      if (s.status == plan::PlanStatus::kOk) {
        seed["raw_length_m"] = s.raw_length_m;
        seed["refined_length_m"] = s.refined_length_m;
      }
      seeds.push_back(std::move(seed));
    }
    out["path"]["seeds"] = std::move(seeds);
    if (route.push_away_m > 0.0) {
      out["path"]["push_away"] = {{"preferred_clearance_m", route.push_away_m},
                                  {"max_lengthening", route.push_max_lengthening},
                                  {"moves", p.push_moves}};
    }
  }
  if (route.trajectory) out["trajectory"] = traj::to_json(*route.trajectory);
  return out;
}

}  // namespace mavnav::pipeline
