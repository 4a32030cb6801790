// `mavnav fly --task t4.1|t4.2|t4.3`: fly a EuRoC Task 4 mission in the built-in simulator, with
// on-board planning, and score it by the contest's rules.
#include <fstream>
#include <iomanip>
#include <iostream>

#include "common.hpp"
#include "mavnav/pipeline/pipelines.hpp"
#include "mavnav/sim/mission.hpp"
#include "mavnav/sim/scoring.hpp"

namespace mavnav::cli {

Runner add_fly_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("fly", "Fly a EuRoC Task 4 mission in simulation and score it");
  struct Args {
    std::string task = "t4.3";
    std::string map;
    std::string pipeline = "mavnav";
    std::uint64_t seed = 1;
    double wind = 0.0;
    bool json = false;
    std::string log;
    double radius = 0.6;
    double vmax = 6.0;  // a 22 m leg must settle within the 10 s cap
    double amax = 5.0;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--task", args->task, "t4.1 | t4.2 | t4.3")->capture_default_str();
  cmd->add_option("--map", args->map, "World map for t4.3 (default: the bundled power plant)");
  cmd->add_option("--pipeline", args->pipeline,
                  "mavnav (A* + shortcut + min-snap) | straight (obstacle-blind lines)")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Seed of sensor noise and gusts")->capture_default_str();
  cmd->add_option("--wind", args->wind, "Mean wind along +x (m/s), gusts of a fifth of it")
      ->capture_default_str();
  cmd->add_option("--radius", args->radius, "Planning safety radius (m)")->capture_default_str();
  cmd->add_option("--vmax", args->vmax, "Trajectory speed limit (m/s)")->capture_default_str();
  cmd->add_option("--amax", args->amax, "Trajectory acceleration limit (m/s²)")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "One JSON document on stdout");
  cmd->add_option("--log", args->log, "Write the 100 Hz flight log (CSV)");
  return [args] {
    sim::Mission mission = sim::make_task(args->task);
    if (!std::isfinite(args->wind)) throw UsageError("--wind: must be a finite number");
    mission.wind.mean_m_s = Eigen::Vector3d(args->wind, 0.0, 0.0);
    mission.wind.gust_sigma_m_s = std::abs(args->wind) / 5.0;
    if (!args->map.empty()) mission.map_path = std::filesystem::absolute(args->map);
    sim::MissionConfig config;
    config.seed = args->seed;
    config.data_root = MAVNAV_DATA_ROOT;
    // The emergency stop must trigger only below the planning radius: it guards against tracking
    // errors, not against the plan itself (0.33 m body + 0.1 m, looking 0.2 s ahead).
    config.safeguard.margin_m = 0.1;
    config.safeguard.horizon_s = 0.2;
    // The physical world: the map with unknown space free (the truth the judge uses), and a
    // planning field that treats unknown space as occupied.
    std::optional<map::LoadedMap> world;
    map::VoxelGrid empty;
    std::unique_ptr<map::DistanceField> truth;
    std::unique_ptr<map::DistanceField> planning;
    if (!mission.map_path.empty()) {
      const auto path =
          mission.map_path.is_absolute() ? mission.map_path : config.data_root / mission.map_path;
      world = map::load_map(path);
      truth = std::make_unique<map::DistanceField>(world->grid, map::UnknownPolicy::kFree);
      planning = std::make_unique<map::DistanceField>(world->grid, map::UnknownPolicy::kOccupied);
      config.field = truth.get();
    } else {
      empty = pipeline::empty_world(mission);
      planning = std::make_unique<map::DistanceField>(empty, map::UnknownPolicy::kFree);
    }
    std::unique_ptr<sim::LegPlanner> planner;
    if (args->pipeline == "mavnav") {
      pipeline::PipelineOptions options;
      options.radius_m = args->radius;
      options.max_speed_m_s = args->vmax;
      options.max_acceleration_m_s2 = args->amax;
      planner = std::make_unique<pipeline::MavnavPipeline>(*planning, options);
    } else if (args->pipeline == "straight") {
      planner = std::make_unique<sim::StraightLinePlanner>();
    } else {
      throw UsageError("--pipeline: expected mavnav or straight, got '" + args->pipeline + "'");
    }
    const auto started = std::chrono::steady_clock::now();
    const sim::MissionResult result = sim::run_mission(mission, config, *planner);
    const double wall_s = milliseconds_since(started) / 1e3;
    if (!args->log.empty()) {
      std::ofstream log(args->log);
      if (!log) throw UsageError("--log: cannot write " + args->log);
      sim::write_log_csv(log, result.log);
    }
    nlohmann::json out = nlohmann::json::parse(result.to_json());
    out["pipeline"] = args->pipeline;
    out["wall_s"] = wall_s;
    out["real_time_factor"] = wall_s > 0 ? result.simulated_s / wall_s : 0.0;
    if (args->json) {
      print_json(out);
    } else {
      const sim::TaskScore& s = result.score;
      std::cout << std::fixed << std::setprecision(3) << "task " << args->task << ", pipeline "
                << args->pipeline << ", seed " << args->seed << "\n"
                << " wp  position                      settled  settle_s  pos_rms_m  rate_rms\n";
      for (std::size_t i = 0; i < s.waypoints.size(); ++i) {
        const auto& w = s.waypoints[i];
        std::cout << std::setw(3) << i + 1 << "  (" << std::setw(7) << w.position.x() << ","
                  << std::setw(7) << w.position.y() << "," << std::setw(7) << w.position.z()
                  << ")  " << (w.settled ? "yes    " : "NO     ") << std::setw(8)
                  << w.settling_time_s << "  " << std::setw(9) << w.position_rms_m << "  "
                  << std::setw(8) << w.angular_rate_rms_rad_s
                  << (w.in_average ? "" : "  (not averaged)") << "\n";
      }
      std::cout << "points: settling " << s.settling_points << " + accuracy " << s.accuracy_points
                << " + angular rate " << s.angular_rate_points << " = " << s.total_points
                << (result.collided ? "  (COLLISION: 0 points)" : "") << "\n"
                << "energy " << result.energy_j << " J, min clearance " << result.min_clearance_m
                << " m, collisions " << result.collisions.size() << ", planning "
                << result.planning_time_s << " s, real-time factor "
                << out["real_time_factor"].get<double>() << "\n";
    }
    return result.collided ? int{kNoResult} : int{kOk};
  };
}

}  // namespace mavnav::cli
