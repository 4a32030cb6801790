#include "core/planner_core.hpp"

#include <chrono>
#include <cmath>
#include <exception>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/mission_source.hpp"
#include "mavnav/core/error.hpp"
#include "mavnav/map/distance_field.hpp"
#include "mavnav/map/map_io.hpp"
#include "mavnav/path/simplify.hpp"
#include "mavnav/pipeline/flight.hpp"
#include "mavnav/pipeline/pipelines.hpp"
#include "mavnav/pipeline/route.hpp"
#include "mavnav/plan/planner.hpp"

namespace mavnav::rosnode {
namespace {

map::UnknownPolicy unknown_policy(const PlannerSettings& settings) {
  if (settings.unknown == "occupied") return map::UnknownPolicy::kOccupied;
  if (settings.unknown == "free") return map::UnknownPolicy::kFree;
  throw Error(ErrorKind::kBadInput,
              "~unknown: expected 'occupied' or 'free', got '" + settings.unknown + "'");
}

pipeline::RouteOptions route_options(const PlannerSettings& settings) {
  pipeline::RouteOptions options;
  options.planner = settings.planner;
  options.radius_m = settings.radius_m;
  options.budget_ms = settings.budget_ms;
  options.trajectory = true;  // every goal is flown
  options.max_speed_m_s = settings.vmax_m_s;
  options.max_acceleration_m_s2 = settings.amax_m_s2;
  options.rate_hz = settings.rate_hz;
  if (!settings.vehicle.empty()) options.vehicle = load_vehicle(settings.vehicle);
  if (settings.frame_id.empty()) throw Error(ErrorKind::kBadInput, "~frame_id: must not be empty");
  if (!std::isfinite(settings.resolution_m) || settings.resolution_m <= 0.0) {
    throw Error(ErrorKind::kBadInput, "~resolution: must be a positive number");
  }
  if (!std::isfinite(settings.cloud_padding_m) || settings.cloud_padding_m < 0.0) {
    throw Error(ErrorKind::kBadInput, "~cloud_padding: must be a number >= 0");
  }
  try {
    pipeline::validate(options);
  } catch (const Error& e) {
    throw Error(ErrorKind::kBadInput, std::string("~") + e.what());
  }
  return options;
}

// Samples at `rate_hz` from 0, plus the end when the grid misses it (as traj's setpoint writers).
std::vector<Setpoint> sample(const traj::Trajectory& trajectory, double rate_hz) {
  const double duration = trajectory.duration();
  const auto count = static_cast<long>(std::floor(duration * rate_hz + 1e-9));
  if (count > 10'000'000) throw Error(ErrorKind::kResourceLimit, "trajectory too long for ~rate");
  std::vector<double> times;
  for (long k = 0; k <= count; ++k) times.push_back(static_cast<double>(k) / rate_hz);
  if (duration - times.back() > 1e-9) times.push_back(duration);
  std::vector<Setpoint> out;
  out.reserve(times.size());
  for (const double t : times) {
    const traj::TrajectorySample s = trajectory.sample(t);
    out.push_back({t, s.position, s.velocity, s.acceleration, s.yaw_rad, s.yaw_rate_rad_s});
  }
  return out;
}

// The leg planner options of ~profile "fly": `mavnav fly`'s, with the node's radius, limits,
// planner, budget and vehicle.
pipeline::PipelineOptions leg_options(const PlannerSettings& settings,
                                      const pipeline::RouteOptions& route) {
  pipeline::FlightOptions flight;
  flight.radius_m = settings.radius_m;
  flight.max_speed_m_s = settings.vmax_m_s;
  flight.max_acceleration_m_s2 = settings.amax_m_s2;
  pipeline::PipelineOptions options = pipeline::mavnav_pipeline_options(flight);
  options.planner = settings.planner;
  options.plan_budget_ms = settings.budget_ms;
  options.vehicle = route.vehicle;
  return options;
}

// A waypoint-mode leg (no trajectory could be fitted to the verified path) as setpoints: the
// polyline at 1 m/s, the slow and safe way the simulator flies such legs node by node.
std::vector<Setpoint> polyline_setpoints(const Eigen::Vector3d& from,
                                         const std::vector<Eigen::Vector3d>& nodes, double yaw_rad,
                                         double rate_hz) {
  constexpr double kSpeed = 1.0;
  std::vector<Setpoint> out;
  double t0 = 0.0;
  Eigen::Vector3d a = from;
  for (const Eigen::Vector3d& b : nodes) {
    const double length = (b - a).norm();
    const double duration = length / kSpeed;
    const Eigen::Vector3d velocity =
        length > 0.0 ? Eigen::Vector3d((b - a) / duration) : Eigen::Vector3d::Zero();
    const auto steps = static_cast<long>(std::ceil(duration * rate_hz));
    for (long k = 0; k < steps; ++k) {
      const double u = static_cast<double>(k) / static_cast<double>(steps);
      out.push_back(
          {t0 + u * duration, a + u * (b - a), velocity, Eigen::Vector3d::Zero(), yaw_rad, 0.0});
    }
    t0 += duration;
    a = b;
  }
  out.push_back({t0, a, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), yaw_rad, 0.0});
  return out;
}

}  // namespace

// One map with its distance field and the planner kept for all queries on it.
struct PlannerWorld {
  PlannerWorld(map::VoxelGrid g, map::UnknownPolicy policy, const pipeline::RouteOptions& options,
               std::string from)
      : grid(std::make_unique<map::VoxelGrid>(std::move(g))),
        field(std::make_unique<map::DistanceField>(*grid, policy)),
        planner(plan::make_planner(options.planner, *field, options.params)),
        refine_planners(std::make_unique<pipeline::RefinePlanners>(*field)),
        source(std::move(from)) {
    if (!planner) {
      std::string names;
      for (const auto& n : plan::planner_names()) names += (names.empty() ? "" : "|") + n;
      throw Error(ErrorKind::kBadInput,
                  "~planner: unknown planner '" + options.planner + "' (" + names + ")");
    }
  }
  std::unique_ptr<map::VoxelGrid> grid;  // the field points into it: it must not move
  std::unique_ptr<map::DistanceField> field;
  std::unique_ptr<plan::Planner> planner;
  std::unique_ptr<pipeline::RefinePlanners> refine_planners;  // the also_refine seeds, kept
  std::string source;
  std::unique_ptr<pipeline::MavnavPipeline> legs;  // ~profile "fly", made at the first goal
};

struct PlannerCore::Impl {
  PlannerSettings settings;
  pipeline::RouteOptions options;
  map::UnknownPolicy policy = map::UnknownPolicy::kOccupied;
  std::unique_ptr<PlannerWorld> world;
};

PlannerCore::PlannerCore(PlannerSettings settings) : impl_(std::make_unique<Impl>()) {
  impl_->options = route_options(settings);
  if (settings.profile != "plan" && settings.profile != "fly") {
    throw Error(ErrorKind::kBadInput,
                "~profile: expected 'plan' or 'fly', got '" + settings.profile + "'");
  }
  impl_->policy = unknown_policy(settings);
  impl_->settings = std::move(settings);
  if (!impl_->settings.map.empty()) {
    impl_->world =
        std::make_unique<PlannerWorld>(map::load_map(impl_->settings.map).grid, impl_->policy,
                                       impl_->options, impl_->settings.map);
  } else if (!impl_->settings.task.empty() || !impl_->settings.mission.empty()) {
    const sim::Mission mission = load_mission_source(impl_->settings.task, impl_->settings.mission);
    const std::string source =
        mission.map_path.empty() ? "empty world of " + mission.name : mission.map_path.string();
    impl_->world = std::make_unique<PlannerWorld>(mission.map_path.empty()
                                                      ? pipeline::empty_world(mission)
                                                      : map::load_map(mission.map_path).grid,
                                                  impl_->policy, impl_->options, source);
  } else {
    // Fail on an unknown planner now, not at the first map.
    const map::VoxelGrid probe(map::Index3(1, 1, 1), 1.0, Eigen::Vector3d::Zero(),
                               map::VoxelState::kFree);
    (void)PlannerWorld(probe, impl_->policy, impl_->options, "");
  }
}

PlannerCore::~PlannerCore() = default;

const PlannerSettings& PlannerCore::settings() const {
  return impl_->settings;
}
bool PlannerCore::has_map() const {
  return impl_->world != nullptr;
}
std::string PlannerCore::map_source() const {
  return impl_->world ? impl_->world->source : std::string();
}
double PlannerCore::resolution() const {
  return impl_->world ? impl_->world->grid->resolution() : impl_->settings.resolution_m;
}

std::string PlannerCore::set_map_from_points(const std::vector<Eigen::Vector3d>& points) {
  const double res = impl_->settings.resolution_m;
  if (points.empty()) return "point cloud has no points";
  // Lattice indices k = floor(p / res): voxel k spans [k·res, (k+1)·res), as OctoMap's do.
  const auto lattice = [res](const Eigen::Vector3d& p) {
    return Eigen::Vector3d((p / res).array().floor());
  };
  Eigen::Vector3d lo = lattice(points.front());
  Eigen::Vector3d hi = lo;
  for (const auto& p : points) {
    if (!p.allFinite()) return "point cloud has a point that is not finite (NaN or inf)";
    lo = lo.cwiseMin(lattice(p));
    hi = hi.cwiseMax(lattice(p));
  }
  const double pad = std::ceil(impl_->settings.cloud_padding_m / res);
  lo.array() -= pad;
  hi.array() += pad;
  const Eigen::Vector3d extent = hi - lo + Eigen::Vector3d::Ones();
  if ((extent.array() > 1e6).any()) {
    return "point cloud spans more than a million voxels along an axis";
  }
  try {
    const map::Index3 size = extent.cast<int>();
    map::check_memory_limit(size, res, map::kDefaultMemoryLimitBytes, "point cloud map");
    map::VoxelGrid grid(size, res, lo * res, map::VoxelState::kFree);
    for (const auto& p : points) {
      grid.set_state(map::Index3((lattice(p) - lo).cast<int>()), map::VoxelState::kOccupied);
    }
    impl_->world = std::make_unique<PlannerWorld>(std::move(grid), impl_->policy, impl_->options,
                                                  "octomap_point_cloud_centers");
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

std::vector<Eigen::Vector3d> PlannerCore::occupied_centres(std::size_t max_count,
                                                           bool* truncated) const {
  std::vector<Eigen::Vector3d> out;
  if (truncated) *truncated = false;
  if (!impl_->world) return out;
  const map::VoxelGrid& grid = *impl_->world->grid;
  for (std::int64_t i = 0; i < grid.voxel_count(); ++i) {
    if (grid.state(i) != map::VoxelState::kOccupied) continue;
    if (out.size() >= max_count) {
      if (truncated) *truncated = true;
      break;
    }
    out.push_back(grid.centre(grid.index_from_linear(i)));
  }
  return out;
}

std::string PlannerCore::with_number(const std::string& status, const std::string& key,
                                     double value) {
  nlohmann::json j = nlohmann::json::parse(status, nullptr, false);
  if (!j.is_object()) return status;
  j[key] = value;
  return j.dump();
}

std::string PlannerCore::rejection_status(const std::string& query, const std::string& reason) {
  return nlohmann::json{{"status", "invalid_query"}, {"query", query}, {"reason", reason}}.dump();
}

QueryOutcome PlannerCore::plan(const std::string& query, const std::string& problem,
                               const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                               double snap_m) {
  QueryOutcome out;
  const auto rejected = [&](const std::string& reason) {
    out.reason = reason;
    out.status = rejection_status(query, reason);
    return out;
  };
  if (!problem.empty()) return rejected(problem);
  if (!impl_->world)
    return rejected("no map yet (set ~map or publish octomap_point_cloud_centers)");
  if (!std::isfinite(snap_m) || snap_m < 0.0) return rejected("tolerance must be a number >= 0");
  try {
    pipeline::RouteOptions options = impl_->options;
    options.snap_m = snap_m;
    PlannerWorld& world = *impl_->world;
    const pipeline::Route route = pipeline::plan_route(*world.planner, *world.field, start, goal,
                                                       options, world.refine_planners.get());
    nlohmann::json status = pipeline::to_json(route);
    status["query"] = query;
    if (route.plan.status == plan::PlanStatus::kOk) out.waypoints = route.plan.waypoints;
    if (route.plan.status != plan::PlanStatus::kOk) {
      out.reason = std::string(plan::to_string(route.plan.status)) + ": " + route.plan.reason;
    } else if (route.trajectory && !route.trajectory->ok()) {
      out.reason = std::string("trajectory ") + traj::to_string(route.trajectory->status) + ": " +
                   route.trajectory->reason;
      status["reason"] = out.reason;
    } else if (route.trajectory) {
      out.setpoints = sample(route.trajectory->trajectory, options.rate_hz);
      out.ok = true;
    }
    out.status = status.dump();
    return out;
  } catch (const std::exception& e) {
    out = QueryOutcome{};
    out.reason = std::string("planning failed: ") + e.what();
    out.status =
        nlohmann::json{{"status", "error"}, {"query", query}, {"reason", out.reason}}.dump();
    return out;
  }
}

QueryOutcome PlannerCore::plan_goal(const std::string& problem, const Eigen::Vector3d& start,
                                    const Eigen::Vector3d& goal) {
  if (impl_->settings.profile != "fly" || !problem.empty() || !impl_->world) {
    return plan("goal", problem, start, goal);
  }
  QueryOutcome out;
  try {
    PlannerWorld& world = *impl_->world;
    if (!world.legs) {
      world.legs = std::make_unique<pipeline::MavnavPipeline>(
          *world.field, leg_options(impl_->settings, impl_->options));
    }
    nlohmann::json status{{"query", "goal"}, {"profile", "fly"}};
    const auto started = std::chrono::steady_clock::now();
    const std::optional<sim::Leg> leg = world.legs->plan_leg(start, goal, 0.0);
    status["planning_ms"] =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started)
            .count();
    status["outcome"] = world.legs->last_outcome();
    if (!leg) {
      out.reason = world.legs->last_outcome();
      status["status"] = "no_path";
      status["reason"] = out.reason;
      out.status = status.dump();
      return out;
    }
    out.waypoints = world.legs->last_path();
    if (leg->mode == sim::Leg::Mode::kTrajectory) {
      const double rate = impl_->options.rate_hz;
      const auto count = static_cast<long>(std::floor(leg->duration_s * rate + 1e-9));
      if (count > 10'000'000) throw Error(ErrorKind::kResourceLimit, "leg too long for ~rate");
      out.setpoints.reserve(static_cast<std::size_t>(count) + 2);
      const auto add = [&](double t) {
        const sim::Setpoint s = leg->reference(t);
        out.setpoints.push_back(
            {t, s.position, s.velocity, s.acceleration, s.yaw_rad, s.yaw_rate_rad_s});
      };
      for (long k = 0; k <= count; ++k) add(static_cast<double>(k) / rate);
      if (leg->duration_s - out.setpoints.back().time_s > 1e-9) add(leg->duration_s);
    } else {
      out.setpoints =
          polyline_setpoints(start, leg->waypoints, leg->yaw_rad, impl_->options.rate_hz);
    }
    nlohmann::json points = nlohmann::json::array();
    for (const Eigen::Vector3d& p : out.waypoints) points.push_back({p.x(), p.y(), p.z()});
    status["status"] = "ok";
    status["waypoints"] = points;
    status["length_m"] = path::length(out.waypoints);
    status["duration_s"] = out.setpoints.back().time_s;
    out.status = status.dump();
    out.ok = true;
    return out;
  } catch (const std::exception& e) {
    out = QueryOutcome{};
    out.reason = std::string("planning failed: ") + e.what();
    out.status =
        nlohmann::json{{"status", "error"}, {"query", "goal"}, {"reason", out.reason}}.dump();
    return out;
  }
}

}  // namespace mavnav::rosnode
