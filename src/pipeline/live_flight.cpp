#include "mavnav/pipeline/live_flight.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "mavnav/core/error.hpp"
#include "mavnav/map/distance_field.hpp"

namespace mavnav::pipeline {

// The trajectory of one (re)plan and its governed clock σ: dσ/dt = s ∈ [0, 1], s kept so that the
// reference's speed s·|v(σ)| stays below √(2·a·d), d the known-free length ahead of σ.
struct LiveMapPipeline::Governed {
  sim::Reference inner;
  double duration_s = 0.0;
  std::vector<Eigen::Vector3d> samples;  // inner positions at σ = k·dt
  std::vector<double> arc;               // arc length at each sample
  double dt = 0.05;
  double known_arc_m = 0.0;  // the path is known free up to this arc length
  double braking = 3.0;
  double margin = 0.3;
  double speed_up = 3.0;
  double look_ahead = 1.5;
  // Clock state, advanced by the reference's calls (run_mission calls it once per step, in order).
  double last_tau = 0.0;
  double sigma = 0.0;
  double s = 0.0;
  double yaw = 0.0;
  sim::Setpoint last;  // the last setpoint handed out: where a replacement starts from

  [[nodiscard]] std::size_t index_at(double sigma_s) const {
    const auto k = static_cast<std::size_t>(std::max(0.0, std::floor(sigma_s / dt)));
    return std::min(k, samples.size() - 1);
  }
  [[nodiscard]] double arc_at(double sigma_s) const {
    const std::size_t k = index_at(sigma_s);
    if (k + 1 >= samples.size()) return arc.back();
    const double f = std::clamp(sigma_s / dt - static_cast<double>(k), 0.0, 1.0);
    return arc[k] + f * (arc[k + 1] - arc[k]);
  }

  sim::Setpoint at(double tau) {
    const double step = tau - last_tau;
    last_tau = tau;
    double s_rate = 0.0;
    if (step > 0.0) {
      const sim::Setpoint here = inner(sigma);
      const double v = here.velocity.norm();
      const double d = known_arc_m - arc_at(sigma) - margin;
      const double allowed = std::sqrt(2.0 * braking * std::max(d, 0.0));
      const double target = d <= 0.0 ? 0.0 : v > 1e-6 ? std::min(1.0, allowed / v) : 1.0;
      const double next = std::min(target, s + speed_up / std::max(v, 0.5) * step);
      s_rate = (next - s) / step;
      s = std::max(next, 0.0);
      sigma = std::min(sigma + s * step, duration_s);
    }
    const sim::Setpoint raw = inner(sigma);
    sim::Setpoint sp = raw;
    sp.velocity = s * raw.velocity;
    Eigen::Vector3d rate_term = s_rate * raw.velocity;
    const double cap = 2.0 * braking;
    if (rate_term.norm() > cap) rate_term *= cap / rate_term.norm();
    sp.acceleration = s * s * raw.acceleration + rate_term;
    sp.jerk = s * s * s * raw.jerk;
    // Yaw towards the path a little ahead (the camera looks where the vehicle goes).
    const double ahead = arc_at(sigma) + look_ahead;
    const auto it = std::lower_bound(arc.begin(), arc.end(), ahead);
    const Eigen::Vector3d target = it == arc.end() ? samples.back() : samples[it - arc.begin()];
    const Eigen::Vector2d horizontal = (target - raw.position).head<2>();
    if (horizontal.norm() > 0.3) yaw = std::atan2(horizontal.y(), horizontal.x());
    sp.yaw_rad = yaw;
    sp.yaw_rate_rad_s = 0.0;
    last = sp;
    return sp;
  }
};

namespace {

double live_elapsed_ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since)
      .count();
}

// A waypoint list as a reference at a modest constant speed (the fallback when no trajectory fits).
sim::Reference polyline_reference(std::vector<Eigen::Vector3d> points, double speed,
                                  double* duration_s) {
  std::vector<double> arc{0.0};
  for (std::size_t i = 1; i < points.size(); ++i) {
    arc.push_back(arc.back() + (points[i] - points[i - 1]).norm());
  }
  *duration_s = arc.back() / speed;
  return [points = std::move(points), arc, speed](double t) {
    sim::Setpoint sp;
    const double a = std::clamp(t * speed, 0.0, arc.back());
    std::size_t i = 1;
    while (i + 1 < arc.size() && arc[i] < a) ++i;
    const double len = arc[i] - arc[i - 1];
    const double f = len > 0 ? (a - arc[i - 1]) / len : 1.0;
    sp.position = points[i - 1] + f * (points[i] - points[i - 1]);
    if (a < arc.back() && len > 0) sp.velocity = speed * (points[i] - points[i - 1]) / len;
    return sp;
  };
}

}  // namespace

LatencyStats latency_stats(std::vector<double> samples_ms) {
  LatencyStats s;
  s.count = static_cast<int>(samples_ms.size());
  if (samples_ms.empty()) return s;
  std::sort(samples_ms.begin(), samples_ms.end());
  const auto pick = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(samples_ms.size()))) -
                   (q > 0 ? 1 : 0);
    return samples_ms[std::min(i, samples_ms.size() - 1)];
  };
  s.median_ms = pick(0.5);
  s.p99_ms = pick(0.99);
  s.max_ms = samples_ms.back();
  return s;
}

std::string LiveFlightStats::to_json() const {
  const auto latency = [](const std::vector<double>& v) {
    const LatencyStats s = latency_stats(v);
    return nlohmann::json{
        {"count", s.count}, {"median_ms", s.median_ms}, {"p99_ms", s.p99_ms}, {"max_ms", s.max_ms}};
  };
  nlohmann::json skipped;
  std::int64_t total_skipped = 0;
  for (std::size_t i = 1; i < scans_skipped.size(); ++i) {
    skipped[map::to_string(static_cast<map::ScanSkip>(i))] = scans_skipped[i];
    total_skipped += scans_skipped[i];
  }
  double voxels = 0.0;
  for (const double v : field_voxels) voxels += v;
  nlohmann::json j = {
      {"scans_integrated", scans_integrated},
      {"scans_skipped", total_skipped},
      {"scans_skipped_by_reason", skipped},
      {"replans", replans},
      {"invalidations", invalidations},
      {"plan_failures", plan_failures},
      {"whole_grid_fields", whole_grid_fields},
      {"known_voxels", known_voxels},
      {"mean_field_voxels", field_voxels.empty() ? 0.0 : voxels / field_voxels.size()},
      {"latency",
       {{"integration", latency(integration_ms)},
        {"check", latency(check_ms)},
        {"field_update", latency(field_ms)},
        {"planning", latency(planning_ms)},
        {"scan_to_trajectory", latency(replan_total_ms)}}}};
  return j.dump(2);
}

LiveMapPipeline::LiveMapPipeline(const map::VoxelGrid& world_like, LiveFlightOptions options)
    : options_(std::move(options)),
      map_(world_like.size(), world_like.resolution(), world_like.origin()) {
  if (!(options_.braking_m_s2 > 0.0) || !(options_.sample_dt_s > 0.0) ||
      !(options_.recheck_radius_m > 0.0) || options_.retry_every_scans < 1) {
    throw Error(ErrorKind::kBadInput, "live flight: braking, sample step, re-check radius > 0");
  }
}

void LiveMapPipeline::set_camera(const sim::DepthCamera& camera) {
  directions_ = camera.directions();
  min_range_m_ = camera.params().min_range_m;
  max_range_m_ = camera.params().max_range_m;
}

bool LiveMapPipeline::wants_frame(const sim::RigidBodyState& estimate, int active_waypoint) {
  const bool finished =
      active_waypoint < 0 || (current_ && current_->sigma >= current_->duration_s);
  const bool same_leg = active_waypoint == active_ || active_waypoint < 0;
  const bool at_rest = estimate.velocity.norm() < 0.05 &&
                       (estimate.position - last_frame_.position).norm() < 0.05 &&
                       estimate.attitude.angularDistance(last_frame_.attitude) < 0.02;
  if (has_frame_ && finished && same_leg && at_rest) return false;
  last_frame_ = estimate;
  has_frame_ = true;
  return true;
}

std::vector<Eigen::Vector3d> LiveMapPipeline::planned_positions() const {
  return current_ ? current_->samples : std::vector<Eigen::Vector3d>{};
}

LiveFlightStats LiveMapPipeline::stats() const {
  LiveFlightStats s = stats_;
  s.scans_integrated = map_.scans_integrated();
  s.scans_skipped = map_.scans_skipped();
  s.known_voxels = map_.known_voxels();
  return s;
}

bool LiveMapPipeline::known_free(const Eigen::Vector3d& p, const Eigen::Vector3d& vehicle) const {
  const map::VoxelGrid& g = map_.grid();
  const map::Index3 v = g.index_of(p);
  if (!g.contains(v) || g.state(v) != map::VoxelState::kFree) return false;
  // Next to the vehicle the body itself proves the space; farther on, the corridor around the
  // centre line must have been seen too.
  if ((p - vehicle).norm() < 1.0) return true;
  for (int a = 0; a < 3; ++a) {
    for (const int d : {-1, 1}) {
      map::Index3 n = v;
      n[a] += d;
      if (g.contains(n) && g.state(n) == map::VoxelState::kUnknown) return false;
    }
  }
  return true;
}

void LiveMapPipeline::update_known_distance(const Eigen::Vector3d& vehicle) {
  Governed& g = *current_;
  std::size_t k = g.index_at(g.sigma);
  // What was known stays known (free voxels do not turn unknown); start from there.
  while (k < g.samples.size() && g.arc[k] <= g.known_arc_m) ++k;
  for (; k < g.samples.size(); ++k) {
    if (!known_free(g.samples[k], vehicle)) {
      g.known_arc_m = std::max(g.known_arc_m, k > 0 ? g.arc[k - 1] : 0.0);
      return;
    }
  }
  g.known_arc_m = std::numeric_limits<double>::infinity();
}

std::optional<sim::Leg> LiveMapPipeline::hold_here(const Eigen::Vector3d& at, double yaw_rad) {
  current_.reset();
  sim::Leg leg;
  leg.mode = sim::Leg::Mode::kTrajectory;
  leg.duration_s = 0.0;
  leg.reference = [at, yaw_rad](double) {
    sim::Setpoint sp;
    sp.position = at;
    sp.yaw_rad = yaw_rad;
    return sp;
  };
  return leg;
}

std::optional<sim::Leg> LiveMapPipeline::replan(const Eigen::Vector3d& estimate, double yaw_rad,
                                                double /*t_s*/) {
  scans_since_attempt_ = 0;
  // A replacement while moving first brakes along the current reference velocity at a_brake (the
  // governed clock kept that stop inside known free space) and is planned from where it stops:
  // starting at rest from the estimate instead would be a step in the reference at speed.
  Eigen::Vector3d from = estimate;
  Eigen::Vector3d brake_from = estimate;
  Eigen::Vector3d brake_velocity = Eigen::Vector3d::Zero();
  double brake_s = 0.0;
  if (current_ && current_->last.velocity.norm() > 0.05) {
    brake_from = current_->last.position;
    brake_velocity = current_->last.velocity;
    brake_s = brake_velocity.norm() / options_.braking_m_s2;
    from = brake_from + 0.5 * brake_s * brake_velocity;
  }
  const map::VoxelGrid& live = map_.grid();
  std::optional<sim::Leg> inner;
  double field_ms = 0.0;
  double planning_ms = 0.0;
  // The local window first; the whole grid when the window has no way through.
  for (int attempt = 0; attempt < 2 && !inner; ++attempt) {
    auto started = std::chrono::steady_clock::now();
    std::unique_ptr<map::VoxelGrid> window;
    if (attempt == 0) {
      Eigen::AlignedBox3d box(from.cwiseMin(goal_), from.cwiseMax(goal_));
      box.min().array() -= options_.window_margin_m;
      box.max().array() += options_.window_margin_m;
      box = box.intersection(Eigen::AlignedBox3d(live.bounds_min(), live.bounds_max()));
      if (box.isEmpty()) continue;
      window = std::make_unique<map::VoxelGrid>(live.cropped(box));
    } else {
      ++stats_.whole_grid_fields;
    }
    const map::VoxelGrid& grid = window ? *window : live;
    const map::DistanceField field(grid, map::UnknownPolicy::kFree);
    field_ms += live_elapsed_ms(started);
    stats_.field_voxels.push_back(static_cast<double>(grid.voxel_count()));
    started = std::chrono::steady_clock::now();
    MavnavPipeline planner(field, options_.pipeline);
    inner = planner.plan_leg(from, goal_, 0.0);
    outcome_ = planner.outcome();
    planning_ms += live_elapsed_ms(started);
  }
  stats_.field_ms.push_back(field_ms);
  stats_.planning_ms.push_back(planning_ms);
  if (!inner) {
    ++stats_.plan_failures;
    if (brake_s > 0.0) {  // brake to the stop point, then hold there
      inner.emplace();
      inner->mode = sim::Leg::Mode::kTrajectory;
      inner->duration_s = 0.0;
      inner->reference = [from](double) {
        sim::Setpoint sp;
        sp.position = from;
        return sp;
      };
    } else {
      return hold_here(from, yaw_rad);
    }
  }
  auto g = std::make_shared<Governed>();
  if (inner->mode == sim::Leg::Mode::kWaypoints) {
    std::vector<Eigen::Vector3d> points{from};
    points.insert(points.end(), inner->waypoints.begin(), inner->waypoints.end());
    g->inner = polyline_reference(std::move(points), 1.0, &g->duration_s);
  } else {
    g->inner = inner->reference;
    g->duration_s = inner->duration_s;
  }
  if (brake_s > 0.0) {
    const double decel = options_.braking_m_s2;
    const Eigen::Vector3d direction = brake_velocity.normalized();
    g->inner = [planned = std::move(g->inner), brake_from, brake_velocity, direction, decel,
                brake_s](double sigma) {
      if (sigma >= brake_s) return planned(sigma - brake_s);
      sim::Setpoint sp;
      sp.position = brake_from + brake_velocity * sigma - 0.5 * decel * sigma * sigma * direction;
      sp.velocity = brake_velocity - decel * sigma * direction;
      sp.acceleration = -decel * direction;
      return sp;
    };
    g->duration_s += brake_s;
  }
  g->dt = options_.sample_dt_s;
  g->braking = options_.braking_m_s2;
  g->margin = options_.stop_margin_m;
  g->speed_up = options_.speed_up_m_s2;
  g->look_ahead = options_.look_ahead_m;
  g->yaw = yaw_rad;
  const auto n = static_cast<std::size_t>(std::ceil(g->duration_s / g->dt)) + 1;
  for (std::size_t k = 0; k < n; ++k) {
    g->samples.push_back(
        g->inner(std::min(static_cast<double>(k) * g->dt, g->duration_s)).position);
    g->arc.push_back(k == 0 ? 0.0 : g->arc.back() + (g->samples[k] - g->samples[k - 1]).norm());
  }
  current_ = g;
  if (brake_s > 0.0) g->s = 1.0;  // continuous with the reference it replaces
  update_known_distance(estimate);
  sim::Leg leg;
  leg.mode = sim::Leg::Mode::kTrajectory;
  leg.duration_s = 0.0;  // the governed clock decides when the end is reached
  leg.reference = [g](double tau) { return g->at(tau); };
  return leg;
}

std::optional<sim::Leg> LiveMapPipeline::plan_leg(const Eigen::Vector3d& from_estimate,
                                                  const Eigen::Vector3d& to, double t_now_s) {
  goal_ = to;
  const double yaw = current_ ? current_->yaw : 0.0;
  return replan(from_estimate, yaw, t_now_s);
}

std::optional<sim::Leg> LiveMapPipeline::on_scan(const sim::DepthScan& scan,
                                                 const sim::RigidBodyState& estimate,
                                                 int active_waypoint, const Eigen::Vector3d& goal) {
  const auto started = std::chrono::steady_clock::now();
  map::RangeScanView view;
  view.t_s = scan.t_s;
  view.origin = scan.origin;
  view.attitude = scan.attitude;
  view.directions = directions_;
  view.ranges = scan.ranges;
  view.min_range_m = min_range_m_;
  view.max_range_m = max_range_m_;
  const map::ScanUpdate update = map_.integrate(view);
  if (update.skipped != map::ScanSkip::kNone) return std::nullopt;
  const double integration_ms = live_elapsed_ms(started);
  stats_.integration_ms.push_back(integration_ms);
  if (active_waypoint < 0) return std::nullopt;
  if (active_waypoint != active_) {  // plan_leg has planned this leg already
    active_ = active_waypoint;
    goal_ = goal;
  }
  const double yaw = current_ ? current_->yaw : 0.0;
  if (!current_) {
    if (++scans_since_attempt_ < options_.retry_every_scans) return std::nullopt;
    ++stats_.replans;
    auto leg = replan(estimate.position, yaw, scan.t_s);
    stats_.replan_total_ms.push_back(live_elapsed_ms(started));
    return leg;
  }
  const auto check_started = std::chrono::steady_clock::now();
  // Newly occupied voxels against the rest of the trajectory: exact distance to each cube.
  Governed& g = *current_;
  bool invalid = false;
  const map::VoxelGrid& grid = map_.grid();
  const double half = 0.5 * grid.resolution();
  const double r2 = options_.recheck_radius_m * options_.recheck_radius_m;
  const std::size_t from = g.index_at(g.sigma);
  for (const std::int64_t v : update.newly_occupied) {
    if (invalid) break;
    const Eigen::Vector3d c = grid.centre(grid.index_from_linear(v));
    for (std::size_t k = from; k < g.samples.size(); ++k) {
      const Eigen::Vector3d gap =
          ((g.samples[k] - c).cwiseAbs().array() - half).cwiseMax(0.0).matrix();
      if (gap.squaredNorm() < r2) {
        invalid = true;
        break;
      }
    }
  }
  stats_.check_ms.push_back(live_elapsed_ms(check_started));
  if (!invalid) {
    update_known_distance(estimate.position);
    return std::nullopt;
  }
  ++stats_.invalidations;
  ++stats_.replans;
  auto leg = replan(estimate.position, yaw, scan.t_s);
  stats_.replan_total_ms.push_back(live_elapsed_ms(started));
  return leg;
}

Flight fly_without_prior_map(const sim::Mission& mission, const MissionWorld& world,
                             const FlightOptions& options, const DepthCameraParams* camera) {
  if (options.pipeline != "mavnav") {
    throw Error(
        ErrorKind::kBadInput,
        "a flight without a prior map needs the mavnav pipeline, not '" + options.pipeline + "'");
  }
  if (!world.has_map()) {
    throw Error(ErrorKind::kBadInput,
                "a flight without a prior map needs a map for the camera (mission '" +
                    mission.name + "' names none)");
  }
  LiveFlightOptions live;
  live.pipeline = mavnav_pipeline_options(options);
  PipelineOptions& p = live.pipeline;
  // Gentler legs than with the whole map: every replan starts by braking, and the camera must
  // keep up with the vehicle (see LiveFlightOptions::max_speed_m_s).
  p.max_speed_m_s = std::min(p.max_speed_m_s, live.max_speed_m_s);
  p.max_acceleration_m_s2 = std::min(p.max_acceleration_m_s2, live.max_acceleration_m_s2);
  p.straight_leg.max_speed_m_s = std::min(p.straight_leg.max_speed_m_s, live.max_speed_m_s);
  p.trajectory_max_resolves = 8;
  p.trajectory_time_allocation_iterations = 20;
  live.recheck_radius_m = p.vehicle.collision_radius_m + p.minimum_radius_margin_m;
  LiveMapPipeline planner(world.grid(), live);
  sim::MissionConfig config = flight_config(options, world);
  config.safeguard.emergency_stop = false;
  if (camera != nullptr) config.vehicle.depth_camera = *camera;
  config.scan_listener = &planner;
  Flight flight;
  flight.pipeline = options.pipeline;
  const auto started = std::chrono::steady_clock::now();
  flight.result = sim::run_mission(mission, config, planner);
  flight.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  flight.real_time_factor = flight.wall_s > 0 ? flight.result.simulated_s / flight.wall_s : 0.0;
  flight.live_map_json = planner.stats().to_json();
  if (!options.keep_log) {
    flight.result.log.clear();
    flight.result.log.shrink_to_fit();
  }
  return flight;
}

}  // namespace mavnav::pipeline
