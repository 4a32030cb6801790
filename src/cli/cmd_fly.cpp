// `mavnav fly`: fly a EuRoC Task 4 mission or one's own mission file in the built-in simulator,
// with on-board planning, and score it by the contest's rules; `--compare` flies pipelines side by
// side over tasks and seeds.
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "common.hpp"
#include "fly_campaign.hpp"
#include "mavnav/core/error.hpp"
#include "mavnav/pipeline/flight.hpp"
#include "mavnav/sim/controller.hpp"
#include "mavnav/sim/mission.hpp"
#include "mavnav/sim/scoring.hpp"
#include "mavnav/view/records.hpp"
#include "mavnav/view/view.hpp"

namespace mavnav::cli {
namespace {

// `degrees` of `flag`, which must lie in (0°, 80°), in radians.
double tilt_rad(double degrees, const char* flag) {
  if (!std::isfinite(degrees) || degrees <= 0 || degrees >= 80) {
    throw UsageError(std::string(flag) + ": expected more than 0 and less than 80 degrees");
  }
  return degrees * 0.017453292519943295;
}

// A controller gain of `flag`: positive, at most 100.
double checked_gain(double gain, const char* flag) {
  if (!std::isfinite(gain) || gain <= 0 || gain > 100) {
    throw UsageError(std::string(flag) + ": expected more than 0, at most 100");
  }
  return gain;
}

struct FlyArgs {
  std::string map;
  std::string map_option;  // --map, the older spelling of MAP
  std::string task = "t4.3";
  std::string mission;
  std::string prior_map;  // --prior-map: "", "none" or "full" (unset: the mission's, full)
  std::string pipeline = "mavnav";
  std::uint64_t seed = 1;
  double wind = 0.0;
  bool json = false;
  std::string log;
  std::string view;
  pipeline::FlightOptions flight;
  double max_tilt_deg = 45.0;       // --max-tilt, into flight.trajectory_max_tilt_rad
  double straight_tilt_deg = 62.0;  // --straight-tilt, into flight.straight_leg.max_tilt_rad
  // --controller-tilt, into flight.controller.max_tilt_rad (VehicleParams' clamp, 65°).
  double controller_tilt_deg = VehicleParams{}.controller_max_tilt_rad * 57.29577951308232;
  // --controller-kp/-kv (all axes), then -kp-z/-kv-z, into flight.controller: LeeGains' defaults.
  double controller_kp = sim::LeeGains{}.position.x();
  double controller_kv = sim::LeeGains{}.velocity.x();
  double controller_kp_z = sim::LeeGains{}.position.z();
  double controller_kv_z = sim::LeeGains{}.velocity.z();
  double controller_ki = pipeline::FlightOptions{}.controller.position_integral.x();
  bool no_straight_legs = false;
  bool compare = false;
  bool no_emergency_stop = false;
  bool with_emergency_stop = false;
  std::string potential_field = "none";  // --potential-field [local|harmonic]
  std::vector<std::string> tasks{"t4.1", "t4.2", "t4.3"};
  std::vector<std::string> pipelines{"mavnav", "classic"};
  std::string seeds = "1-20";
  int threads = 1;
};

// "1-20", "3", "1,4,9" or a mix ("1-3,7").
std::vector<std::uint64_t> parse_seeds(const std::string& text) {
  std::vector<std::uint64_t> seeds;
  std::stringstream stream(text);
  std::string item;
  const auto number = [&](const std::string& s) -> std::uint64_t {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 18) {
      throw UsageError("--seeds: '" + text + "' is not a list of seeds like 1-20 or 1,4,9");
    }
    return std::stoull(s);
  };
  while (std::getline(stream, item, ',')) {
    const auto dash = item.find('-');
    if (dash == std::string::npos) {
      seeds.push_back(number(item));
      continue;
    }
    const std::uint64_t lo = number(item.substr(0, dash));
    const std::uint64_t hi = number(item.substr(dash + 1));
    if (hi < lo || hi - lo >= 10000) throw UsageError("--seeds: bad range '" + item + "'");
    for (std::uint64_t s = lo; s <= hi; ++s) seeds.push_back(s);
  }
  if (seeds.empty() || seeds.size() > 10000) {
    throw UsageError("--seeds: expected 1 to 10000 seeds, got '" + text + "'");
  }
  return seeds;
}

nlohmann::json row_json(const pipeline::ComparisonRow& r) {
  return {{"task", r.task},
          {"pipeline", r.pipeline},
          {"flights", r.flights},
          {"mean_points", r.mean_points},
          {"min_points", r.min_points},
          {"settled_waypoints", r.settled},
          {"waypoints", r.waypoints},
          {"mean_total_settling_time_s", r.mean_total_settling_s},
          {"position_rms_m", r.position_rms_m},
          {"mean_energy_j", r.mean_energy_j},
          {"mean_transit_energy_j", r.mean_transit_energy_j},
          {"collisions", r.collisions},
          {"flights_collided", r.flights_collided},
          {"mean_planning_time_s", r.mean_planning_s},
          {"real_time_factor", r.real_time_factor}};
}

nlohmann::json flight_json(const pipeline::FlightSummary& f) {
  return {{"task", f.task},
          {"pipeline", f.pipeline},
          {"seed", f.seed},
          {"points", f.points},
          {"settled_waypoints", f.settled},
          {"waypoints", f.waypoints},
          {"total_settling_time_s", f.total_settling_s},
          {"position_rms_m", f.position_rms_m},
          {"energy_j", f.energy_j},
          {"transit_energy_j", f.transit_energy_j},
          {"collisions", f.collisions},
          {"min_clearance_m", finite_or_null(f.min_clearance_m)},
          {"planning_time_s", f.planning_s},
          {"wall_s", f.wall_s},
          {"real_time_factor", f.real_time_factor}};
}

double ratio(double a, double b) {
  return b != 0.0 ? a / b : std::numeric_limits<double>::quiet_NaN();
}

// --wind: mean wind along +x, gusts of σ a fifth of it.
void apply_wind(const FlyArgs& args, const CLI::App& cmd, sim::Mission& mission) {
  if (cmd.count("--wind") == 0) return;
  check_range(args.wind, "--wind", -sim::kMaxWindSpeed_m_s, sim::kMaxWindSpeed_m_s, "m/s");
  mission.wind.mean_m_s = Eigen::Vector3d(args.wind, 0.0, 0.0);
  mission.wind.gust_sigma_m_s = std::abs(args.wind) / 5.0;
}

// The mission named by --mission (with MAP or --map replacing its map), else by --task.
sim::Mission chosen_mission(const FlyArgs& args, const CLI::App& cmd, std::string* source) {
  sim::Mission mission;
  *source = args.task;
  if (!args.mission.empty()) {
    if (cmd.count("--task") > 0) throw UsageError("--task and --mission exclude each other");
    mission = sim::load_mission(args.mission);
    *source = args.mission;
  } else {
    mission = sim::make_task(args.task);
  }
  if (!args.map.empty() && !args.map_option.empty()) {
    throw UsageError("give the map either as MAP or with --map, not both");
  }
  const std::string map = args.map.empty() ? args.map_option : args.map;
  if (!map.empty()) mission.map_path = std::filesystem::absolute(map);
  if (!args.prior_map.empty()) mission.prior_map = args.prior_map == "full";
  return mission;
}

int run_compare(const FlyArgs& args, const CLI::App& cmd) {
  pipeline::ComparisonOptions options;
  options.tasks = args.tasks;
  std::string source;
  if (!args.mission.empty()) {
    if (cmd.count("--tasks") > 0) throw UsageError("--tasks and --mission exclude each other");
    options.missions.push_back(chosen_mission(args, cmd, &source));
    options.tasks = {options.missions.back().name};
  } else if (cmd.count("--wind") > 0) {
    for (const auto& t : options.tasks) options.missions.push_back(sim::make_task(t));
  }
  if (!args.prior_map.empty() && options.missions.empty()) {
    for (const auto& t : options.tasks) options.missions.push_back(sim::make_task(t));
  }
  for (auto& m : options.missions) {
    apply_wind(args, cmd, m);
    if (!args.prior_map.empty()) m.prior_map = args.prior_map == "full";
  }
  options.pipelines = args.pipelines;
  options.seeds = parse_seeds(args.seeds);
  if (args.threads < 1 || args.threads > 256) throw UsageError("-j: expected 1 to 256 threads");
  options.threads = args.threads;
  options.flight = args.flight;
  options.data_root = MAVNAV_DATA_ROOT;
  if (options.missions.empty()) {
    for (const auto& t : options.tasks) (void)sim::make_task(t);  // unknown names → exit 2 early
  }
  const auto started = std::chrono::steady_clock::now();
  const pipeline::Comparison c = pipeline::compare(options);
  const double wall_s = milliseconds_since(started) / 1e3;

  // Ratios of the first pipeline to the second, per task (mavnav/classic by default).
  struct Ratio {
    std::string task;
    double energy, transit_energy, settling, points;
    double points_first, points_second;  // shown instead of a ratio when the second scored 0
  };
  std::vector<Ratio> ratios;
  if (options.pipelines.size() >= 2) {
    for (std::size_t t = 0; t < options.tasks.size(); ++t) {
      const auto& a = c.rows[t * options.pipelines.size()];
      const auto& b = c.rows[t * options.pipelines.size() + 1];
      ratios.push_back({a.task, ratio(a.mean_energy_j, b.mean_energy_j),
                        ratio(a.mean_transit_energy_j, b.mean_transit_energy_j),
                        ratio(a.mean_total_settling_s, b.mean_total_settling_s),
                        ratio(a.mean_points, b.mean_points), a.mean_points, b.mean_points});
    }
  }
  if (args.json) {
    nlohmann::json out;
    out["seeds"] = options.seeds;
    out["threads"] = options.threads;
    out["wall_s"] = wall_s;
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& r : c.rows) rows.push_back(row_json(r));
    out["rows"] = rows;
    nlohmann::json flights = nlohmann::json::array();
    for (const auto& f : c.flights) flights.push_back(flight_json(f));
    out["flights"] = flights;
    nlohmann::json rj = nlohmann::json::array();
    for (const auto& r : ratios) {
      rj.push_back({{"task", r.task},
                    {"of", options.pipelines[0] + "/" + options.pipelines[1]},
                    {"energy", finite_or_null(r.energy)},
                    {"transit_energy", finite_or_null(r.transit_energy)},
                    {"total_settling_time", finite_or_null(r.settling)},
                    {"points", finite_or_null(r.points)}});
    }
    out["ratios"] = rj;
    print_json(out);
    return kOk;
  }
  std::cout << std::fixed << std::setprecision(2) << options.seeds.size() << " seeds, "
            << options.threads << " thread(s), " << wall_s << " s wall\n\n"
            << "| task | pipeline | points mean (min) | settled | Σ settling s | pos RMS m | "
               "energy kJ | transit kJ | collisions (flights) | planning s | RTF |\n"
            << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : c.rows) {
    std::cout << "| " << r.task << " | " << r.pipeline << " | " << std::setprecision(2)
              << r.mean_points << " (" << r.min_points << ") | " << r.settled << "/" << r.waypoints
              << " | " << r.mean_total_settling_s << " | " << std::setprecision(3)
              << r.position_rms_m << " | " << std::setprecision(1) << r.mean_energy_j / 1e3 << " | "
              << std::setprecision(2) << r.mean_transit_energy_j / 1e3 << " | " << r.collisions
              << " (" << r.flights_collided << ") | " << std::setprecision(2) << r.mean_planning_s
              << " | " << std::setprecision(0) << r.real_time_factor << " |\n";
  }
  if (!ratios.empty()) {
    std::cout << "\n| task | " << options.pipelines[0] << "/" << options.pipelines[1]
              << ": energy | transit energy | Σ settling | points |\n|---|---|---|---|---|\n"
              << std::setprecision(2);
    for (const auto& r : ratios) {
      std::cout << "| " << r.task << " | " << r.energy << " | " << r.transit_energy << " | "
                << r.settling << " | ";
      if (std::isfinite(r.points)) {
        std::cout << r.points;
      } else {
        std::cout << r.points_first << " vs " << r.points_second;
      }
      std::cout << " |\n";
    }
  }
  return kOk;
}

int run_single(const FlyArgs& args, const CLI::App& cmd) {
  std::string source;
  sim::Mission mission = chosen_mission(args, cmd, &source);
  apply_wind(args, cmd, mission);
  const pipeline::MissionWorld world(mission, MAVNAV_DATA_ROOT);
  if (world.has_map()) sim::check_mission_inside(mission, world.grid(), source);
  if (const std::string reason = pipeline::unreachable_waypoint(mission, world, source);
      !reason.empty()) {
    if (args.json) print_json({{"status", "unreachable"}, {"reason", reason}});
    std::cerr << "mavnav fly: unreachable: " << reason << '\n';
    return kNoResult;
  }
  pipeline::FlightOptions options = args.flight;
  options.pipeline = args.pipeline;
  options.seed = args.seed;
  const pipeline::Flight flight = pipeline::fly(mission, world, options);
  const sim::MissionResult& result = flight.result;
  Outputs files({args.mission, mission.map_path.string()});
  if (!args.log.empty()) {
    std::ostringstream log;
    sim::write_log_csv(log, result.log);
    files.add("--log", args.log, log.str());
  }
  if (!args.view.empty()) {
    // The view reads the flight through the same CSV a user would hand `mavnav view --log`.
    std::stringstream csv;
    sim::write_log_csv(csv, result.log);
    view::ViewScene scene;
    scene.title =
        result.task + " — " + args.pipeline + " pipeline, seed " + std::to_string(args.seed);
    scene.flight = view::read_flight_log_csv(csv, "flight log");
    // The mission's points (start, then each published waypoint) stand for the path.
    scene.path.push_back(mission.start_position);
    for (const auto& w : mission.waypoints) scene.path.push_back(w.position);
    scene.metrics = {{"points", std::to_string(result.score.total_points)},
                     {"collisions", std::to_string(result.collisions.size())}};
    for (auto& m : view::flight_metrics(view::summarize_flight(scene.flight)))
      scene.metrics.push_back(m);
    std::ostringstream page;
    view::write_view_html(page, world.grid(), scene, view::load_viewer_assets(viewer_dir()));
    files.add("--view", args.view, page.str());
  }
  files.commit();
  nlohmann::json out = nlohmann::json::parse(result.to_json());
  out["pipeline"] = args.pipeline;
  out["potential_field"] = options.potential_field;
  out["potential_field_kind"] = !options.potential_field           ? "none"
                                : options.harmonic_potential_field ? "harmonic"
                                                                   : "local";
  if (!flight.harmonic_fields.empty()) {
    nlohmann::json fields = nlohmann::json::array();
    for (const auto& f : flight.harmonic_fields) {
      fields.push_back({{"solved", f.solved},
                        {"reason", f.reason},
                        {"sweeps", f.sweeps},
                        {"solved_voxels", f.solved_voxels},
                        {"solve_ms", f.solve_ms}});
    }
    out["harmonic_fields"] = fields;
  }
  out["emergency_stop"] = pipeline::flight_config(options, world).safeguard.emergency_stop;
  out["wall_s"] = flight.wall_s;
  out["real_time_factor"] = flight.real_time_factor;
  // Only flights without a prior map add keys: the full-map document stays as before (the Python
  // binding's fly() returns the same document).
  if (!flight.live_map_json.empty()) {
    out["prior_map"] = "none";
    out["live_map"] = nlohmann::json::parse(flight.live_map_json);
  }
  if (args.json) {
    print_json(out);
  } else {
    const sim::TaskScore& s = result.score;
    std::cout << std::fixed << std::setprecision(3) << "mission " << result.task << ", pipeline "
              << args.pipeline << ", seed " << args.seed << "\n"
              << " wp  position                      settled  settle_s  pos_rms_m  rate_rms\n";
    for (std::size_t i = 0; i < s.waypoints.size(); ++i) {
      const auto& w = s.waypoints[i];
      std::cout << std::setw(3) << i + 1 << "  (" << std::setw(7) << w.position.x() << ","
                << std::setw(7) << w.position.y() << "," << std::setw(7) << w.position.z() << ")  "
                << (w.settled ? "yes    " : "NO     ") << std::setw(8) << w.settling_time_s << "  "
                << std::setw(9) << w.position_rms_m << "  " << std::setw(8)
                << w.angular_rate_rms_rad_s << (w.in_average ? "" : "  (not averaged)") << "\n";
      if (i < result.legs.size() && !result.legs[i].planned) {
        std::cout << "     not planned: " << result.legs[i].plan_outcome << "\n";
      }
    }
    std::cout << "points: settling " << s.settling_points << " + accuracy " << s.accuracy_points
              << " + angular rate " << s.angular_rate_points << " = " << s.total_points
              << (result.collided ? "  (COLLISION: 0 points)" : "") << "\n"
              << "energy " << result.energy_j << " J (transit "
              << out["transit_energy_j"].get<double>() << " J), min clearance "
              << result.min_clearance_m << " m, collisions " << result.collisions.size()
              << ", planning " << result.planning_time_s << " s, real-time factor "
              << flight.real_time_factor << "\n";
  }
  return result.collided ? int{kNoResult} : int{kOk};
}

}  // namespace

Runner add_fly_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "fly", "Fly a EuRoC Task 4 mission or a mission file in simulation and score it");
  auto args = std::make_shared<FlyArgs>();
  cmd->add_option("MAP", args->map, "World map (default: the task's or the mission file's)");
  cmd->add_option("--map", args->map_option, "Same as MAP");
  cmd->add_option("--task", args->task, "t4.1 | t4.2 | t4.3")->capture_default_str();
  cmd->add_option("--mission", args->mission, "Own mission (YAML, see docs/sim.md)");
  cmd->add_option("--prior-map", args->prior_map,
                  "full: plan on the whole map; none: map with the depth camera while flying")
      ->check(CLI::IsMember({"none", "full"}));
  cmd->add_option("--pipeline", args->pipeline,
                  "mavnav (A* + shortcut + min-snap) | classic (the report's planner, waypoint "
                  "by waypoint) | straight (obstacle-blind lines)")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Seed of sensor noise and gusts")->capture_default_str();
  cmd->add_option("--wind", args->wind, "Mean wind along +x (m/s), gusts of a fifth of it")
      ->capture_default_str();
  cmd->add_option("--radius", args->flight.radius_m, "mavnav: planning safety radius (m)")
      ->capture_default_str();
  cmd->add_option("--vmax", args->flight.max_speed_m_s, "mavnav: trajectory speed limit (m/s)")
      ->capture_default_str();
  cmd->add_option("--amax", args->flight.max_acceleration_m_s2,
                  "mavnav: trajectory acceleration limit (m/s²)")
      ->capture_default_str();
  cmd->add_option("--accel-lead", args->flight.acceleration_lead_s,
                  "mavnav: feed the trajectory's acceleration this far ahead (s)")
      ->capture_default_str();
  cmd->add_option("--terminal-warp", args->flight.terminal_time_constant_s,
                  "mavnav: time constant U of the trajectory's terminal glide (s, 0 = off)")
      ->capture_default_str();
  cmd->add_option("--segment", args->flight.max_segment_length_m,
                  "mavnav: longest minimum-snap piece (m)")
      ->capture_default_str();
  cmd->add_option("--max-tilt", args->max_tilt_deg, "mavnav: trajectory tilt limit (degrees)")
      ->capture_default_str();
  cmd->add_option("--max-body-rate", args->flight.trajectory_max_body_rate_rad_s,
                  "mavnav: trajectory body-rate limit (rad/s)")
      ->capture_default_str();
  cmd->add_option("--thrust-fraction", args->flight.thrust_limit_fraction,
                  "mavnav: share of the maximum thrust the trajectory may use")
      ->capture_default_str();
  cmd->add_flag("--no-straight-legs", args->no_straight_legs,
                "mavnav: minimum snap also for one-segment paths (no envelope profile)");
  cmd->add_option("--straight-vmax", args->flight.straight_leg.max_speed_m_s,
                  "mavnav: speed limit of one-segment legs (m/s)")
      ->capture_default_str();
  cmd->add_option("--straight-tilt", args->straight_tilt_deg,
                  "mavnav: tilt limit of one-segment legs (degrees)")
      ->capture_default_str();
  cmd->add_option("--straight-thrust", args->flight.straight_leg.thrust_limit_fraction,
                  "mavnav: share of the maximum thrust one-segment legs may use")
      ->capture_default_str();
  cmd->add_option("--straight-brake-thrust",
                  args->flight.straight_leg.braking_thrust_limit_fraction,
                  "mavnav: share of the maximum thrust one-segment legs may brake with")
      ->capture_default_str();
  cmd->add_option("--straight-rate", args->flight.straight_leg.max_body_rate_rad_s,
                  "mavnav: body-rate limit of one-segment legs (rad/s)")
      ->capture_default_str();
  cmd->add_option("--straight-final-ramp", args->flight.straight_leg.min_final_ramp_s,
                  "mavnav: shortest last ramp (braking to rest) of one-segment legs (s)")
      ->capture_default_str();
  cmd->add_option(
         "--straight-warp", args->flight.straight_terminal_time_constant_s,
         "mavnav: terminal warp U of one-segment legs (s; --terminal-warp 0 turns both off)")
      ->capture_default_str();
  cmd->add_option("--controller-tilt", args->controller_tilt_deg,
                  "mavnav: the position controller's tilt clamp (degrees; classic keeps 60)")
      ->capture_default_str();
  cmd->add_option("--controller-kp", args->controller_kp,
                  "mavnav: the position controller's position gain (N/m, all axes)")
      ->capture_default_str();
  cmd->add_option("--controller-kv", args->controller_kv,
                  "mavnav: the position controller's velocity gain (N·s/m, all axes)")
      ->capture_default_str();
  cmd->add_option("--controller-kp-z", args->controller_kp_z,
                  "mavnav: the position controller's vertical position gain (N/m)")
      ->capture_default_str();
  cmd->add_option("--controller-kv-z", args->controller_kv_z,
                  "mavnav: the position controller's vertical velocity gain (N·s/m)")
      ->capture_default_str();
  cmd->add_option("--controller-ki", args->controller_ki,
                  "mavnav: the position controller's integral gain (N/(m·s), all axes; 0 = off)")
      ->capture_default_str();
  cmd->add_option("--hover-kp", args->flight.controller.hover_position_xy,
                  "mavnav: horizontal position gain at rest in the settling ball (N/m; 0 = off)")
      ->capture_default_str();
  cmd->add_option("--hover-kv", args->flight.controller.hover_velocity_xy,
                  "mavnav: horizontal velocity gain at rest in the settling ball (N·s/m)")
      ->capture_default_str();
  cmd->add_option("--straight-ramp", args->flight.straight_leg.min_ramp_s,
                  "mavnav: shortest acceleration ramp of one-segment legs (s)")
      ->capture_default_str();
  cmd->add_flag("--no-emergency-stop", args->no_emergency_stop,
                "Fly every pipeline without the emergency stop");
  cmd->add_flag("--emergency-stop", args->with_emergency_stop,
                "Fly every pipeline with the emergency stop (default: all but classic)");
  cmd->add_option("--potential-field", args->potential_field,
                  "Off unless given. Add a potential field to the controller near obstacles: "
                  "local (the bare flag: the report's repulsion, appendix C.2) or harmonic (the "
                  "ascent of each leg goal's harmonic potential, docs/sim.md)")
      ->expected(0, 1)
      ->default_str("local")
      ->check(CLI::IsMember({"local", "harmonic"}));
  cmd->add_flag("--json", args->json, "One JSON document on stdout");
  cmd->add_option("--log", args->log, "Write the 100 Hz flight log (CSV)");
  cmd->add_option("--view", args->view,
                  "Also write a self-contained 3D HTML view of the map and the flight");
  cmd->add_flag("--compare", args->compare,
                "Fly --pipelines on --tasks over --seeds and print a side-by-side table");
  cmd->add_option("--tasks", args->tasks, "--compare: tasks")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--pipelines", args->pipelines, "--compare: pipelines (ratios: first/second)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--seeds", args->seeds, "--compare: seeds, e.g. 1-20 or 1,4,9")
      ->capture_default_str();
  cmd->add_option("-j,--threads", args->threads, "--compare, --campaign: flights in parallel")
      ->capture_default_str();
  auto campaign = std::make_shared<CampaignArgs>();
  add_campaign_options(*cmd, *campaign);
  return [args, campaign, cmd] {
    if (args->no_emergency_stop && args->with_emergency_stop) {
      throw UsageError("--emergency-stop and --no-emergency-stop exclude each other");
    }
    if (cmd->count("--potential-field") > 0) {
      args->flight.potential_field = true;
      args->flight.harmonic_potential_field = args->potential_field == "harmonic";
    }
    if (args->no_emergency_stop) args->flight.emergency_stop = false;
    if (args->with_emergency_stop) args->flight.emergency_stop = true;
    if (!std::isfinite(args->flight.acceleration_lead_s) || args->flight.acceleration_lead_s < 0 ||
        args->flight.acceleration_lead_s > 1.0) {
      throw UsageError("--accel-lead: expected 0 to 1 s");
    }
    if (!std::isfinite(args->flight.terminal_time_constant_s) ||
        args->flight.terminal_time_constant_s < 0 || args->flight.terminal_time_constant_s > 10.0) {
      throw UsageError("--terminal-warp: expected 0 to 10 s");
    }
    if (!std::isfinite(args->flight.max_segment_length_m) ||
        args->flight.max_segment_length_m < 0.1 || args->flight.max_segment_length_m > 1000.0) {
      throw UsageError("--segment: expected 0.1 to 1000 m");
    }
    args->flight.trajectory_max_tilt_rad = tilt_rad(args->max_tilt_deg, "--max-tilt");
    args->flight.straight_leg.max_tilt_rad = tilt_rad(args->straight_tilt_deg, "--straight-tilt");
    args->flight.controller.max_tilt_rad = tilt_rad(args->controller_tilt_deg, "--controller-tilt");
    args->flight.controller.position.setConstant(
        checked_gain(args->controller_kp, "--controller-kp"));
    args->flight.controller.velocity.setConstant(
        checked_gain(args->controller_kv, "--controller-kv"));
    args->flight.controller.position.z() = checked_gain(args->controller_kp_z, "--controller-kp-z");
    args->flight.controller.velocity.z() = checked_gain(args->controller_kv_z, "--controller-kv-z");
    if (!std::isfinite(args->controller_ki) || args->controller_ki < 0 ||
        args->controller_ki > 100) {
      throw UsageError("--controller-ki: expected 0 to 100");
    }
    args->flight.controller.position_integral.setConstant(args->controller_ki);
    for (const double gain :
         {args->flight.controller.hover_position_xy, args->flight.controller.hover_velocity_xy}) {
      if (!std::isfinite(gain) || gain < 0 || gain > 100) {
        throw UsageError("--hover-kp, --hover-kv: expected 0 to 100");
      }
    }
    if (args->no_straight_legs) args->flight.straight_legs = false;
    if (!std::isfinite(args->flight.straight_leg.thrust_limit_fraction) ||
        args->flight.straight_leg.thrust_limit_fraction <= 0 ||
        args->flight.straight_leg.thrust_limit_fraction > 1) {
      throw UsageError("--straight-thrust: expected more than 0, at most 1");
    }
    if (!std::isfinite(args->flight.straight_leg.braking_thrust_limit_fraction) ||
        args->flight.straight_leg.braking_thrust_limit_fraction <= 0 ||
        args->flight.straight_leg.braking_thrust_limit_fraction > 1) {
      throw UsageError("--straight-brake-thrust: expected more than 0, at most 1");
    }
    if (!std::isfinite(args->flight.straight_leg.min_ramp_s) ||
        args->flight.straight_leg.min_ramp_s < 0.05 || args->flight.straight_leg.min_ramp_s > 5) {
      throw UsageError("--straight-ramp: expected 0.05 to 5 s");
    }
    if (!std::isfinite(args->flight.straight_leg.min_final_ramp_s) ||
        args->flight.straight_leg.min_final_ramp_s < 0.05 ||
        args->flight.straight_leg.min_final_ramp_s > 5) {
      throw UsageError("--straight-final-ramp: expected 0.05 to 5 s");
    }
    if (!std::isfinite(args->flight.straight_terminal_time_constant_s) ||
        args->flight.straight_terminal_time_constant_s < 0 ||
        args->flight.straight_terminal_time_constant_s > 10.0) {
      throw UsageError("--straight-warp: expected 0 to 10 s");
    }
    if (!std::isfinite(args->flight.thrust_limit_fraction) ||
        args->flight.thrust_limit_fraction <= 0 || args->flight.thrust_limit_fraction > 1) {
      throw UsageError("--thrust-fraction: expected more than 0, at most 1");
    }
    check_positive(args->flight.trajectory_max_body_rate_rad_s, "--max-body-rate", 100.0, "rad/s");
    check_range(args->flight.straight_leg.max_speed_m_s, "--straight-vmax", 0.05, 100.0, "m/s");
    check_positive(args->flight.straight_leg.max_body_rate_rad_s, "--straight-rate", 100.0,
                   "rad/s");
    check_positive(args->flight.radius_m, "--radius", 100.0, "m");
    check_range(args->flight.max_speed_m_s, "--vmax", 0.05, 100.0, "m/s");
    check_range(args->flight.max_acceleration_m_s2, "--amax", 0.05, 100.0, "m/s²");
    if (campaign->requested(*cmd)) {
      if (args->threads < 1 || args->threads > 256)
        throw UsageError("-j: expected 1 to 256 threads");
      return run_campaign_command(*campaign, *cmd, args->seed, args->json, args->threads,
                                  args->flight);
    }
    if (args->compare) {
      for (const char* single : {"--log", "--view", "--task", "--seed"}) {
        if (cmd->count(single) > 0) {
          throw UsageError(std::string("--compare: ") + single +
                           " does not apply (use --tasks or --mission, --seeds)");
        }
      }
      return run_compare(*args, *cmd);
    }
    return run_single(*args, *cmd);
  };
}

}  // namespace mavnav::cli
