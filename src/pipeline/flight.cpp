#include "mavnav/pipeline/flight.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "mavnav/core/error.hpp"
#include "mavnav/map/map_io.hpp"
#include "mavnav/pipeline/live_flight.hpp"
#include "mavnav/plan/grid_search.hpp"

namespace mavnav::pipeline {

MissionWorld::MissionWorld(const sim::Mission& mission, const std::filesystem::path& data_root) {
  if (mission.map_path.empty()) {
    grid_ = std::make_unique<map::VoxelGrid>(empty_world(mission));
    planning_ = std::make_unique<map::DistanceField>(*grid_, map::UnknownPolicy::kFree);
    return;
  }
  const auto path =
      mission.map_path.is_absolute() ? mission.map_path : data_root / mission.map_path;
  grid_ = std::make_unique<map::VoxelGrid>(map::load_map(path).grid);
  truth_ = std::make_unique<map::DistanceField>(*grid_, map::UnknownPolicy::kFree);
  planning_ = std::make_unique<map::DistanceField>(*grid_, map::UnknownPolicy::kOccupied);
}

std::string unreachable_waypoint(const sim::Mission& mission, const MissionWorld& world,
                                 const std::string& source) {
  if (!world.has_map()) return {};
  const map::DistanceField& field = world.planning();
  const map::VoxelGrid& grid = field.grid();
  plan::GridSearch search(field);
  const plan::Traversability& free_space = search.traversability(0.0);
  const auto component = [&](const Eigen::Vector3d& p) -> std::int32_t {
    const map::Index3 v = grid.index_of(p);
    return grid.contains(v) ? free_space.component[search.padded_index(v)] : 0;
  };
  const auto where = [](const Eigen::Vector3d& p) {
    std::ostringstream s;
    s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
    return s.str();
  };
  std::int32_t start = component(mission.start_position);
  if (mission.start_on_ground) {  // the vehicle stands in the floor's voxel: look up from there
    map::Index3 v = grid.index_of(mission.start_position);
    for (; start == 0 && grid.contains(v) && v.z() + 1 < grid.size().z(); ++v.z()) {
      start = free_space.component[search.padded_index(v + map::Index3(0, 0, 1))];
    }
  }
  if (start == 0) {  // nothing to fly from: an input error, not an unreachable goal
    throw Error(ErrorKind::kBadInput,
                source + ": start " + where(mission.start_position) +
                    (mission.start_on_ground ? " has no free space above it in the map"
                                             : " lies inside an obstacle (a blocked voxel)"));
  }
  for (std::size_t i = 0; i < mission.waypoints.size(); ++i) {
    const Eigen::Vector3d& p = mission.waypoints[i].position;
    const std::string key = source + ": waypoints[" + std::to_string(i) + "].position " + where(p);
    const std::int32_t c = component(p);
    if (c == 0) {
      const map::Index3 v = grid.index_of(p);
      return key + " lies in " +
             (grid.contains(v) ? std::string("an ") + map::to_string(grid.state(v)) + " voxel"
                               : std::string("no voxel of the map"));
    }
    if (c != start) return key + " is not connected to the start through free space";
  }
  return {};
}

MissionWorld::MissionWorld(map::VoxelGrid grid)
    : grid_(std::make_unique<map::VoxelGrid>(std::move(grid))) {
  truth_ = std::make_unique<map::DistanceField>(*grid_, map::UnknownPolicy::kFree);
  planning_ = std::make_unique<map::DistanceField>(*grid_, map::UnknownPolicy::kOccupied);
}

std::vector<std::string> pipeline_names() {
  return {"mavnav", "classic", "straight"};
}

PipelineOptions mavnav_pipeline_options(const FlightOptions& options) {
  PipelineOptions p;
  p.radius_m = options.radius_m;
  p.max_speed_m_s = options.max_speed_m_s;
  p.max_acceleration_m_s2 = options.max_acceleration_m_s2;
  p.acceleration_lead_s = options.acceleration_lead_s;
  p.terminal_time_constant_s = options.terminal_time_constant_s;
  p.max_segment_length_m = options.max_segment_length_m;
  p.trajectory_max_tilt_rad = options.trajectory_max_tilt_rad;
  p.trajectory_max_body_rate_rad_s = options.trajectory_max_body_rate_rad_s;
  p.thrust_limit_fraction = options.thrust_limit_fraction;
  p.straight_legs = options.straight_legs;
  p.straight_leg = options.straight_leg;
  p.straight_terminal_time_constant_s = options.straight_terminal_time_constant_s;
  p.plan_budget_ms = 60'000.0;  // a backstop only: the expansion budget decides (determinism)
  return p;
}

sim::MissionConfig flight_config(const FlightOptions& options, const MissionWorld& world) {
  sim::MissionConfig config;
  config.seed = options.seed;
  config.field = world.truth();
  // Below the smallest planning radius (0.45 m): the stop guards against tracking errors, not
  // against the plan (sim::SafeguardOptions' 0.2 m / 0.5 s would stop legs planned at 0.6 m that
  // pass an obstacle at speed).
  config.safeguard.margin_m = 0.1;
  config.safeguard.horizon_s = 0.2;
  config.safeguard.potential_field = options.potential_field;
  config.safeguard.emergency_stop = options.emergency_stop.value_or(options.pipeline != "classic");
  if (options.pipeline == "mavnav") config.gains = options.controller;
  return config;
}

Flight fly(const sim::Mission& mission, const MissionWorld& world, const FlightOptions& options) {
  if (!mission.prior_map) return fly_without_prior_map(mission, world, options);
  std::unique_ptr<sim::LegPlanner> planner;
  if (options.pipeline == "mavnav") {
    planner = std::make_unique<MavnavPipeline>(world.planning(), mavnav_pipeline_options(options));
  } else if (options.pipeline == "classic") {
    planner = std::make_unique<ClassicPipeline>(world.planning());
  } else if (options.pipeline == "straight") {
    planner = std::make_unique<sim::StraightLinePlanner>();
  } else {
    throw Error(ErrorKind::kBadInput, "unknown pipeline '" + options.pipeline +
                                          "' (expected mavnav, classic or straight)");
  }
  sim::MissionConfig config = flight_config(options, world);
  Flight flight;
  flight.pipeline = options.pipeline;
  if (options.potential_field && options.harmonic_potential_field) {
    std::shared_ptr<const HarmonicGuidance> guidance = options.harmonic_guidance;
    if (!guidance) {
      guidance = std::make_shared<HarmonicGuidance>(mission, world.planning(), options.harmonic);
    }
    config.safeguard.field_direction = [guidance](int waypoint, const Eigen::Vector3d& p) {
      return guidance->direction(waypoint, p);
    };
    flight.harmonic_fields = guidance->legs();
  }
  const auto started = std::chrono::steady_clock::now();
  flight.result = sim::run_mission(mission, config, *planner);
  flight.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  flight.real_time_factor = flight.wall_s > 0 ? flight.result.simulated_s / flight.wall_s : 0.0;
  if (!options.keep_log) {
    flight.result.log.clear();
    flight.result.log.shrink_to_fit();
  }
  return flight;
}

FlightSummary summarize(const std::string& task, const Flight& flight) {
  const sim::MissionResult& r = flight.result;
  FlightSummary s;
  s.task = task;
  s.pipeline = flight.pipeline;
  s.seed = r.seed;
  s.points = r.score.total_points;
  s.waypoints = static_cast<int>(r.score.waypoints.size());
  double sq = 0.0;
  int averaged = 0;
  for (const auto& w : r.score.waypoints) {
    s.settled += w.settled ? 1 : 0;
    s.total_settling_s += w.settling_time_s;
    if (w.in_average) {
      sq += w.position_rms_m * w.position_rms_m;
      ++averaged;
    }
  }
  s.position_rms_m = averaged ? std::sqrt(sq / averaged) : 0.0;
  s.energy_j = r.energy_j;
  for (const auto& l : r.legs) {
    s.transit_energy_j += l.transit_energy_j;
  }
  s.collisions = static_cast<int>(r.collisions.size());
  s.min_clearance_m = r.min_clearance_m;
  s.planning_s = r.planning_time_s;
  s.wall_s = flight.wall_s;
  s.real_time_factor = flight.real_time_factor;
  return s;
}

Comparison compare(const ComparisonOptions& options) {
  if ((options.tasks.empty() && options.missions.empty()) || options.pipelines.empty() ||
      options.seeds.empty()) {
    throw Error(ErrorKind::kBadInput, "compare: needs at least one task, pipeline and seed");
  }
  if (options.threads < 1) throw Error(ErrorKind::kBadInput, "compare: threads must be ≥ 1");
  const auto known = pipeline_names();
  for (const auto& p : options.pipelines) {
    if (std::find(known.begin(), known.end(), p) == known.end()) {
      throw Error(ErrorKind::kBadInput, "compare: unknown pipeline '" + p + "'");
    }
  }
  std::vector<sim::Mission> missions = options.missions;
  if (missions.empty()) {
    for (const auto& t : options.tasks) missions.push_back(sim::make_task(t));
  }
  std::vector<std::string> names;
  std::vector<std::unique_ptr<MissionWorld>> worlds;
  for (const auto& m : missions) {
    names.push_back(m.name);
    worlds.push_back(std::make_unique<MissionWorld>(m, options.data_root));
    if (worlds.back()->has_map()) sim::check_mission_inside(m, worlds.back()->grid(), m.name);
  }
  // The harmonic fields depend on the mission only: solved once, read by every flight.
  std::vector<std::shared_ptr<const HarmonicGuidance>> guidance(missions.size());
  if (options.flight.potential_field && options.flight.harmonic_potential_field &&
      !options.flight.harmonic_guidance) {
    for (std::size_t t = 0; t < missions.size(); ++t) {
      guidance[t] = std::make_shared<HarmonicGuidance>(missions[t], worlds[t]->planning(),
                                                       options.flight.harmonic);
    }
  }
  const std::size_t per_task = options.pipelines.size() * options.seeds.size();
  const std::size_t total = missions.size() * per_task;
  Comparison out;
  out.flights.resize(total);
  std::vector<double> simulated(total, 0.0);
  // Each index is one independent flight writing only its own slot: the schedule cannot change a
  // result.
  const auto run = [&](std::size_t i) {
    const std::size_t task = i / per_task;
    const std::size_t pipeline = (i % per_task) / options.seeds.size();
    const std::size_t seed = i % options.seeds.size();
    FlightOptions f = options.flight;
    if (guidance[task]) f.harmonic_guidance = guidance[task];
    f.pipeline = options.pipelines[pipeline];
    f.seed = options.seeds[seed];
    f.keep_log = false;
    const Flight flight = fly(missions[task], *worlds[task], f);
    out.flights[i] = summarize(names[task], flight);
    simulated[i] = flight.result.simulated_s;
  };
  if (options.threads == 1) {
    for (std::size_t i = 0; i < total; ++i) run(i);
  } else {
    tbb::task_arena arena(options.threads);
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, total, 1),
                        [&](const tbb::blocked_range<std::size_t>& range) {
                          for (std::size_t i = range.begin(); i != range.end(); ++i) run(i);
                        });
    });
  }
  for (std::size_t t = 0; t < missions.size(); ++t) {
    for (std::size_t p = 0; p < options.pipelines.size(); ++p) {
      ComparisonRow row;
      row.task = names[t];
      row.pipeline = options.pipelines[p];
      row.min_points = std::numeric_limits<double>::infinity();
      double rms_sq = 0.0;
      double simulated_s = 0.0;
      double wall_s = 0.0;
      for (std::size_t s = 0; s < options.seeds.size(); ++s) {
        const std::size_t i = t * per_task + p * options.seeds.size() + s;
        const FlightSummary& f = out.flights[i];
        ++row.flights;
        row.mean_points += f.points;
        row.min_points = std::min(row.min_points, f.points);
        row.settled += f.settled;
        row.waypoints += f.waypoints;
        row.mean_total_settling_s += f.total_settling_s;
        rms_sq += f.position_rms_m * f.position_rms_m;
        row.mean_energy_j += f.energy_j;
        row.mean_transit_energy_j += f.transit_energy_j;
        row.collisions += f.collisions;
        row.flights_collided += f.collisions > 0 ? 1 : 0;
        row.mean_planning_s += f.planning_s;
        simulated_s += simulated[i];
        wall_s += f.wall_s;
      }
      const double n = row.flights;
      row.mean_points /= n;
      row.mean_total_settling_s /= n;
      row.position_rms_m = std::sqrt(rms_sq / n);
      row.mean_energy_j /= n;
      row.mean_transit_energy_j /= n;
      row.mean_planning_s /= n;
      row.real_time_factor = wall_s > 0 ? simulated_s / wall_s : 0.0;
      out.rows.push_back(row);
    }
  }
  return out;
}

}  // namespace mavnav::pipeline
