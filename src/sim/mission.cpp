#include "mavnav/sim/mission.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mavnav/core/error.hpp"
#include "mavnav/map/map_io.hpp"
#include "mavnav/sim/scan_listener.hpp"

namespace mavnav::sim {
namespace {

// Clearance of a point from the map (when there is one) and the ground plane z = 0.
struct World {
  const map::DistanceField* field = nullptr;

  // The field's bound: conservative by up to √3/2 voxel; used on board (safeguards, take-off).
  [[nodiscard]] double clearance(const Eigen::Vector3d& p) const {
    const double ground = p.z();
    return field ? std::min(ground, field->clearance(p)) : ground;
  }

  // The judge's clearance: exact wherever a collision could be declared.
  [[nodiscard]] double true_clearance(const Eigen::Vector3d& p, double radius) const {
    const double ground = p.z();
    return field ? std::min(ground, field->exact_clearance(p, radius)) : ground;
  }

  [[nodiscard]] Eigen::Vector3d away_from_obstacles(const Eigen::Vector3d& p) const {
    if (!field || p.z() <= field->clearance(p)) return Eigen::Vector3d::UnitZ();
    return field->gradient(p);
  }
};

Mission empty_world_task(const std::string& name, int sensor_count) {
  Mission m;
  m.name = name;
  m.start_position = {0.0, 0.0, 1.0};
  m.settle_s = 30.0;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(20, 0, 9), Eigen::Vector3d(20, 20, 1),
                                   Eigen::Vector3d(0, 20, 9), Eigen::Vector3d(0, 0, 1)}) {
    m.waypoints.push_back({p, 60.0, 0.0});
  }
  m.pose_sensors.resize(static_cast<std::size_t>(sensor_count));
  return m;
}

std::string sensor_event_kind(SensorEvent::Kind k) {
  switch (k) {
    case SensorEvent::Kind::kFailed:
      return "failed";
    case SensorEvent::Kind::kRecovered:
      return "recovered";
    case SensorEvent::Kind::kActivated:
      return "activated";
  }
  return "unknown";
}

nlohmann::json vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

}  // namespace

std::vector<std::string> task_names() {
  return {"t4.1", "t4.2", "t4.3"};
}

Mission make_task(const std::string& name) {
  if (name == "t4.1") return empty_world_task(name, 1);
  if (name == "t4.2") {
    Mission m = empty_world_task(name, 2);
    // In flight, 70 s after the settle: the active sensor's output freezes for good.
    m.pose_sensors[0].failures.push_back(
        {FailureKind::kFrozen, 100.0, std::numeric_limits<double>::infinity(), 0.0});
    return m;
  }
  if (name == "t4.3") {
    Mission m;
    m.name = name;
    m.start_position = {0.0, 0.0, 0.18};
    m.start_on_ground = true;
    m.settle_s = 30.0;
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(2, -27, 15), Eigen::Vector3d(20, -15, 15),
                                     Eigen::Vector3d(25, 0, 5), Eigen::Vector3d(0, 0, 1)}) {
      m.waypoints.push_back({p, 110.0, 0.0});
    }
    m.pose_sensors.resize(1);
    m.map_path = "data/euroc_power_plant_2015.bt";
    return m;
  }
  throw Error(ErrorKind::kBadInput, "unknown task '" + name + "' (expected t4.1, t4.2 or t4.3)");
}

std::optional<Leg> StraightLinePlanner::plan_leg(const Eigen::Vector3d& from_estimate,
                                                 const Eigen::Vector3d& to, double /*t_now_s*/) {
  const MinimumJerkLine line(from_estimate, to, max_speed_m_s_, max_accel_m_s2_);
  Leg leg;
  leg.mode = Leg::Mode::kTrajectory;
  leg.duration_s = line.duration_s();
  leg.reference = [line](double t) { return line.at(t); };
  return leg;
}

MissionResult run_mission(const Mission& mission, const MissionConfig& config,
                          LegPlanner& planner) {
  if (!std::isfinite(config.physics_rate_hz) || config.physics_rate_hz < 500.0) {
    throw Error(ErrorKind::kBadInput, "mission: physics rate must be ≥ 500 Hz");
  }
  const double steps_per_log_real = config.physics_rate_hz / config.log_rate_hz;
  const long steps_per_log = std::lround(steps_per_log_real);
  if (!(config.log_rate_hz > 0) || steps_per_log < 1 ||
      std::abs(steps_per_log_real - static_cast<double>(steps_per_log)) > 1e-9) {
    throw Error(ErrorKind::kBadInput, "mission: the log rate must divide the physics rate");
  }
  if (mission.waypoints.empty() || mission.pose_sensors.empty()) {
    throw Error(ErrorKind::kBadInput,
                "mission '" + mission.name + "': needs at least one waypoint and one pose sensor");
  }
  double total_s = mission.settle_s;
  std::vector<double> publish_s;
  for (const auto& w : mission.waypoints) {
    if (!w.position.allFinite() || !(w.duration_s > 0) || !std::isfinite(w.duration_s)) {
      throw Error(ErrorKind::kBadInput, "mission '" + mission.name +
                                            "': waypoints need finite positions and durations > 0");
    }
    publish_s.push_back(total_s);
    total_s += w.duration_s;
  }
  if (!(mission.settle_s >= 0) || total_s > 1e5) {
    throw Error(ErrorKind::kBadInput, "mission '" + mission.name + "': settle ≥ 0, total ≤ 1e5 s");
  }

  // The world.
  std::unique_ptr<map::LoadedMap> loaded;
  std::unique_ptr<map::DistanceField> owned_field;
  const map::DistanceField* field = config.field;
  if (!field && !mission.map_path.empty()) {
    const auto path =
        mission.map_path.is_absolute() ? mission.map_path : config.data_root / mission.map_path;
    loaded = std::make_unique<map::LoadedMap>(map::load_map(path));
    owned_field = std::make_unique<map::DistanceField>(loaded->grid, map::UnknownPolicy::kFree);
    field = owned_field.get();
  }
  const World world{field};
  const double radius = config.vehicle.collision_radius_m;
  // The judge arms once the vehicle is clear; a hovering start that is not clear would never arm
  // and fly "without collisions" through whatever it started in.
  if (!mission.start_on_ground) {
    if (const double c = world.true_clearance(mission.start_position, radius); c < radius) {
      std::ostringstream s;
      s << "mission '" << mission.name << "': start (" << mission.start_position.x() << ", "
        << mission.start_position.y() << ", " << mission.start_position.z() << ") is "
        << std::max(c, 0.0) << " m from an obstacle, inside the vehicle's collision radius "
        << radius << " m";
      throw Error(ErrorKind::kBadInput, s.str());
    }
  }
  const double dt = 1.0 / config.physics_rate_hz;
  const SafeguardOptions& guard = config.safeguard;

  RigidBodyState start;
  start.position = mission.start_position;
  Multirotor body(config.vehicle);
  body.reset(start, mission.start_on_ground);
  Wind wind(mission.wind, derive_seed(config.seed, 0));
  Imu imu(mission.imu, derive_seed(config.seed, 1));
  std::vector<PoseSensor> sensors;
  for (std::size_t i = 0; i < mission.pose_sensors.size(); ++i) {
    sensors.emplace_back(mission.pose_sensors[i], static_cast<int>(i),
                         derive_seed(config.seed, 2 + i));
  }
  Estimator estimator(config.estimator, mission.pose_sensors, start, 0.0);
  std::optional<DepthCamera> camera;
  double next_frame_s = 0.0;
  if (config.scan_listener) {
    camera.emplace(config.vehicle.depth_camera, derive_seed(config.seed, 1000));
    config.scan_listener->set_camera(*camera);
  }
  const LeeController controller(config.vehicle, config.gains);
  PositionIntegrator integrator(config.gains, config.vehicle.total_mass_kg());

  MissionResult result;
  result.task = mission.name;
  result.seed = config.seed;
  result.takeoff_height_m = std::numeric_limits<double>::quiet_NaN();

  // Take-off: straight up to the first height with clearance, then on to the take-off height.
  std::optional<MinimumJerkLine> takeoff;
  if (mission.start_on_ground) {
    // Climb in small steps out of the clearance shell of what the vehicle stands on. Clearance
    // must keep growing on the way (within a voxel of the field's rounding): a drop means
    // something overhead, and the column is rejected rather than flown through.
    const double step = 0.05;
    const double tolerance = field ? field->grid().resolution() : 1e-9;
    const int budget = static_cast<int>(std::ceil(config.takeoff_search_m / step));
    std::optional<Eigen::Vector3d> first_clear;
    double best = -1.0;
    for (int i = 0; i <= budget && !first_clear; ++i) {
      const Eigen::Vector3d p = mission.start_position + Eigen::Vector3d(0, 0, i * step);
      const double c = world.clearance(p);
      if (c >= radius + config.takeoff_margin_m) {
        first_clear = p;
      } else if (c < best - tolerance) {
        throw Error(ErrorKind::kBadInput, "mission '" + mission.name +
                                              "': the take-off column above the start is blocked");
      }
      best = std::max(best, c);
    }
    if (!first_clear) {
      throw Error(ErrorKind::kBadInput,
                  "mission '" + mission.name + "': no height with " +
                      std::to_string(radius + config.takeoff_margin_m) + " m clearance within " +
                      std::to_string(config.takeoff_search_m) + " m above the start");
    }
    Eigen::Vector3d target = *first_clear;
    target.z() = std::max(target.z(), mission.start_position.z() + mission.takeoff_height_m);
    if (field && !field->segment_clear(*first_clear, target, radius)) {
      throw Error(ErrorKind::kBadInput,
                  "mission '" + mission.name + "': the take-off column above the start is blocked");
    }
    takeoff.emplace(mission.start_position, target, config.takeoff_speed_m_s,
                    config.takeoff_accel_m_s2);
    result.takeoff_height_m = target.z();
  }

  // Leg state.
  int active = -1;
  std::optional<Leg> leg;
  double leg_start_s = 0.0;
  std::size_t cursor = 0;
  Setpoint hold;
  hold.position = mission.start_position;
  bool stopped = false;
  double stopped_since_s = 0.0;
  std::vector<WaypointWindow> windows;
  const auto plan = [&](int index, double t) {
    LegStats& stats = result.legs[static_cast<std::size_t>(index)];
    const auto& target = mission.waypoints[static_cast<std::size_t>(index)];
    const auto wall_start = std::chrono::steady_clock::now();
    leg = planner.plan_leg(estimator.state().position, target.position, t);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    stats.planning_time_s += wall;
    result.planning_time_s += wall;
    stats.planned = leg.has_value();
    if (stats.replans == 0) stats.plan_outcome = planner.outcome();
    leg_start_s = t;
    cursor = 0;
    if (leg && leg->mode == Leg::Mode::kWaypoints && leg->waypoints.empty()) leg.reset();
    if (leg && leg->mode == Leg::Mode::kTrajectory && !leg->reference) leg.reset();
    hold = Setpoint{};
    hold.position = estimator.state().position;
    hold.yaw_rad = target.yaw_rad;
  };

  bool armed = world.true_clearance(mission.start_position, radius) >= radius;
  bool in_contact = false;
  double min_clearance = std::numeric_limits<double>::infinity();
  double error_sq_sum = 0.0;
  long error_samples = 0;
  const double energy_scale =
      config.vehicle.thrust_coefficient * config.vehicle.moment_coefficient * dt;

  const auto log_row = [&](double t, const Setpoint& sp) {
    LogRow row;
    const RigidBodyState& s = body.state();
    row.t_s = t;
    row.position = s.position;
    row.attitude_wxyz = {s.attitude.w(), s.attitude.x(), s.attitude.y(), s.attitude.z()};
    row.velocity = s.velocity;
    row.body_rate = s.body_rate;
    row.estimated_position = estimator.state().position;
    row.setpoint_position = sp.position;
    for (int i = 0; i < kRotorCount; ++i) {
      row.rotor_speed_rad_s[static_cast<std::size_t>(i)] = body.rotor_speeds()[i];
    }
    row.waypoint = active;
    return row;
  };

  const long total_steps = std::lround(total_s / dt);
  result.log.reserve(static_cast<std::size_t>(total_steps / steps_per_log + 2));
  result.legs.resize(mission.waypoints.size());
  Setpoint setpoint = hold;
  result.log.push_back(log_row(0.0, setpoint));
  // Energy so far at each log row, for the transit energy once the settling times are known.
  std::vector<double> energy_at_row;
  energy_at_row.reserve(result.log.capacity());
  energy_at_row.push_back(0.0);
  std::size_t next = 0;
  for (long k = 0; k < total_steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (next < mission.waypoints.size() && t + 1e-9 >= publish_s[next]) {
      active = static_cast<int>(next++);
      windows.push_back({mission.waypoints[static_cast<std::size_t>(active)].position, t, 0.0});
      plan(active, t);
      stopped = false;
      result.legs[static_cast<std::size_t>(active)].min_clearance_m =
          std::numeric_limits<double>::infinity();
    }
    const RigidBodyState& estimate = estimator.state();

    // Setpoint.
    if (stopped || (active >= 0 && !leg)) {
      setpoint = hold;
    } else if (active < 0) {
      setpoint = takeoff ? takeoff->at(t) : hold;
    } else if (leg->mode == Leg::Mode::kTrajectory) {
      double tau = t - leg_start_s;
      if (leg->duration_s > 0) tau = std::min(tau, leg->duration_s);
      setpoint = leg->reference(tau);
    } else {
      if (cursor + 1 < leg->waypoints.size() &&
          (estimate.position - leg->waypoints[cursor]).norm() < config.waypoint_switch_radius_m) {
        ++cursor;
      }
      setpoint = Setpoint{};
      setpoint.position = leg->waypoints[cursor];
      setpoint.yaw_rad = leg->yaw_rad;
    }

    // Safeguards (not during take-off, which starts inside the ground's clearance shell).
    Eigen::Vector3d repulsion = Eigen::Vector3d::Zero();
    if (active >= 0) {
      if (guard.potential_field) {
        const double c = world.clearance(estimate.position);
        if (c < guard.influence_m) {
          std::optional<Eigen::Vector3d> guided;
          if (guard.field_direction) guided = guard.field_direction(active, estimate.position);
          const Eigen::Vector3d away =
              guided ? *guided : world.away_from_obstacles(estimate.position);
          const double n = away.norm();
          if (n > 1e-9) {
            repulsion = guard.repulsion_gain_per_s2 * (guard.influence_m - c) / n * away;
          }
        }
      }
      LegStats& stats = result.legs[static_cast<std::size_t>(active)];
      const auto too_close = [&] {
        const double limit = radius + guard.margin_m;
        return world.clearance(estimate.position + guard.horizon_s * estimate.velocity) < limit ||
               world.clearance(estimate.position) < limit;
      };
      if (guard.emergency_stop && !stopped && too_close()) {
        stopped = true;
        stopped_since_s = t;
        hold = Setpoint{};
        hold.position = estimate.position;
        hold.yaw_rad = setpoint.yaw_rad;
        setpoint = hold;
        ++stats.emergency_stops;
        ++result.emergency_stops;
      } else if (stopped && t - stopped_since_s >= guard.replan_after_s &&
                 estimate.velocity.norm() < 0.1 && stats.replans < guard.max_replans_per_leg) {
        ++stats.replans;
        plan(active, t);
        stopped = false;
      }
    }

    if (setpoint.soft_hover > 0.0) setpoint.soft_hover *= integrator.hover_share();
    const ControlOutput control =
        controller.compute(estimate, setpoint, repulsion + integrator.acceleration());
    integrator.update(estimate, setpoint, control, dt);
    wind.step(dt);
    body.step(control.rotor_speed_rad_s, wind.velocity(), dt);
    const double t_next = static_cast<double>(k + 1) * dt;
    const RigidBodyState& truth = body.state();

    const double clearance = world.true_clearance(truth.position, radius);
    if (!armed) {
      armed = clearance >= radius;
    } else {
      min_clearance = std::min(min_clearance, clearance);
      if (active >= 0) {
        auto& leg_min = result.legs[static_cast<std::size_t>(active)].min_clearance_m;
        leg_min = std::min(leg_min, clearance);
      }
      if (clearance < radius) {
        if (!in_contact && result.collisions.size() < config.max_recorded_collisions) {
          result.collisions.push_back({t_next, truth.position, clearance});
        }
        if (!in_contact && active >= 0) ++result.legs[static_cast<std::size_t>(active)].collisions;
        in_contact = true;
        ++result.collision_steps;
      } else {
        in_contact = false;
      }
    }
    if (active >= 0) {
      LegStats& stats = result.legs[static_cast<std::size_t>(active)];
      const double cos_tilt = std::clamp(truth.attitude.toRotationMatrix()(2, 2), -1.0, 1.0);
      stats.max_tilt_rad = std::max(stats.max_tilt_rad, std::acos(cos_tilt));
      if (control.saturated) stats.saturated_s += dt;
    }
    const double power_sum = body.rotor_speeds().cwiseAbs().array().cube().sum();
    result.energy_j += power_sum * energy_scale;
    if (active >= 0)
      result.legs[static_cast<std::size_t>(active)].energy_j += power_sum * energy_scale;

    estimator.predict(imu.measure(t_next, body.specific_force_body(), truth.body_rate, dt), dt);
    for (auto& sensor : sensors) {
      if (const auto m = sensor.poll(t_next, truth)) estimator.update(*m);
    }
    estimator.check_timeouts(t_next);
    if (t_next >= mission.settle_s) {
      const double e = (estimator.state().position - truth.position).norm();
      result.max_estimate_error_m = std::max(result.max_estimate_error_m, e);
      error_sq_sum += e * e;
      ++error_samples;
    }
    if (camera && t_next + 1e-9 >= next_frame_s) {
      next_frame_s += 1.0 / camera->params().rate_hz;
      if (config.scan_listener->wants_frame(estimator.state(), active)) {
        const DepthScan scan =
            camera->capture(t_next, truth, estimator.state(), field ? &field->grid() : nullptr);
        const Eigen::Vector3d goal =
            active >= 0 ? mission.waypoints[static_cast<std::size_t>(active)].position
                        : mission.start_position;
        if (auto replaced = config.scan_listener->on_scan(scan, estimator.state(), active, goal);
            replaced && active >= 0) {
          leg = std::move(replaced);
          leg_start_s = t_next;
          cursor = 0;
          stopped = false;
        }
      }
    }
    if ((k + 1) % steps_per_log == 0) {
      result.log.push_back(log_row(t_next, setpoint));
      energy_at_row.push_back(result.energy_j);
    }
  }

  for (std::size_t i = 0; i < windows.size(); ++i) {
    windows[i].end_s = i + 1 < windows.size() ? windows[i + 1].published_s : total_s;
  }
  result.collided = result.collision_steps > 0;
  result.min_clearance_m = min_clearance;
  result.rms_estimate_error_m = error_samples ? std::sqrt(error_sq_sum / error_samples) : 0.0;
  result.sensor_events = estimator.events();
  result.final_active_sensor = estimator.active_sensor();
  result.simulated_s = static_cast<double>(total_steps) * dt;
  result.score = score_task(result.log, windows, result.collided, config.scoring);
  const double log_dt = 1.0 / config.log_rate_hz;
  const auto energy_at = [&](double t) {
    const auto row = static_cast<long>(std::lround(t / log_dt));
    const long last = static_cast<long>(energy_at_row.size()) - 1;
    return energy_at_row[static_cast<std::size_t>(std::clamp(row, 0L, last))];
  };
  for (std::size_t i = 0; i < result.score.waypoints.size() && i < result.legs.size(); ++i) {
    const WaypointScore& w = result.score.waypoints[i];
    const double from = w.published_s;
    const double delay = i == 0 ? config.scoring.first_waypoint_delay_s : 0.0;
    const double until = std::min(from + delay + w.settling_time_s, windows[i].end_s);
    result.legs[i].transit_energy_j = energy_at(until) - energy_at(from);
  }
  return result;
}

std::string MissionResult::to_json() const {
  const auto finite_or_null = [](double v) -> nlohmann::json {
    if (std::isfinite(v)) return v;
    return nullptr;
  };
  nlohmann::json j;
  j["task"] = task;
  j["seed"] = seed;
  j["points"] = {{"settling", score.settling_points},
                 {"accuracy", score.accuracy_points},
                 {"angular_rate", score.angular_rate_points},
                 {"total", score.total_points}};
  j["mean_settling_time_s"] = score.mean_settling_time_s;
  j["mean_position_rms_m"] = score.mean_position_rms_m;
  j["mean_angular_rate_rms_rad_s"] = score.mean_angular_rate_rms_rad_s;
  j["energy_j"] = energy_j;
  double transit = 0.0;
  for (const auto& l : legs) transit += l.transit_energy_j;
  j["transit_energy_j"] = transit;
  double total_settling = 0.0;
  int settled = 0;
  for (const auto& w : score.waypoints) {
    total_settling += w.settling_time_s;
    settled += w.settled ? 1 : 0;
  }
  j["total_settling_time_s"] = total_settling;
  j["settled_waypoints"] = settled;
  j["min_clearance_m"] = finite_or_null(min_clearance_m);
  j["collided"] = collided;
  j["collision_steps"] = collision_steps;
  nlohmann::json collisions_json = nlohmann::json::array();
  for (const auto& c : collisions) {
    collisions_json.push_back(
        {{"t_s", c.t_s}, {"position", vec(c.position)}, {"clearance_m", c.clearance_m}});
  }
  j["collisions"] = collisions_json;
  j["takeoff_height_m"] = finite_or_null(takeoff_height_m);
  j["planning_time_s"] = planning_time_s;
  j["emergency_stops"] = emergency_stops;
  j["max_estimate_error_m"] = max_estimate_error_m;
  j["rms_estimate_error_m"] = rms_estimate_error_m;
  j["final_active_sensor"] = final_active_sensor;
  j["simulated_s"] = simulated_s;
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : sensor_events) {
    events.push_back({{"t_s", e.t_s},
                      {"sensor", e.sensor},
                      {"event", sensor_event_kind(e.kind)},
                      {"reason", to_string(e.reason)}});
  }
  j["sensor_events"] = events;
  nlohmann::json waypoints = nlohmann::json::array();
  for (std::size_t i = 0; i < score.waypoints.size(); ++i) {
    const auto& w = score.waypoints[i];
    nlohmann::json item = {{"position", vec(w.position)},
                           {"published_s", w.published_s},
                           {"settled", w.settled},
                           {"settling_time_s", w.settling_time_s},
                           {"position_rms_m", w.position_rms_m},
                           {"angular_rate_rms_rad_s", w.angular_rate_rms_rad_s},
                           {"in_average", w.in_average}};
    if (i < legs.size()) {
      const auto& l = legs[i];
      item["planning_time_s"] = l.planning_time_s;
      item["planned"] = l.planned;
      item["plan_outcome"] = l.plan_outcome;
      item["replans"] = l.replans;
      item["emergency_stops"] = l.emergency_stops;
      item["energy_j"] = l.energy_j;
      item["transit_energy_j"] = l.transit_energy_j;
      item["min_clearance_m"] = finite_or_null(l.min_clearance_m);
      item["collisions"] = l.collisions;
      item["max_tilt_rad"] = l.max_tilt_rad;
      item["saturated_s"] = l.saturated_s;
    }
    waypoints.push_back(item);
  }
  j["waypoints"] = waypoints;
  return j.dump(2);
}

}  // namespace mavnav::sim
