// `mavnav plan MAP --start X,Y,Z --goal X,Y,Z`: one path through the map.
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

#include "common.hpp"
#include "mavnav/core/vehicle.hpp"
#include "mavnav/path/simplify.hpp"
#include "mavnav/pipeline/route.hpp"
#include "mavnav/plan/planner.hpp"
#include "mavnav/traj/min_snap.hpp"
#include "mavnav/traj/trajectory.hpp"
#include "mavnav/view/records.hpp"
#include "mavnav/view/view.hpp"

namespace mavnav::cli {

int exit_code_for(plan::PlanStatus status) {
  switch (status) {
    case plan::PlanStatus::kOk:
      return kOk;
    case plan::PlanStatus::kNoPath:
      return kNoResult;
    case plan::PlanStatus::kBudgetExhausted:
      return kBudgetExhausted;
    case plan::PlanStatus::kInvalidQuery:
      return kBadInput;
  }
  return kBadInput;
}

namespace {

// `--param NAME=NUMBER`, repeatable.
plan::PlannerParams parse_planner_params(const std::vector<std::string>& items) {
  plan::PlannerParams params;
  for (const std::string& item : items) {
    const std::size_t eq = item.find('=');
    std::size_t used = 0;
    double value = 0.0;
    try {
      if (eq != std::string::npos) value = std::stod(item.substr(eq + 1), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (eq == std::string::npos || eq == 0 || used == 0 || used != item.size() - eq - 1 ||
        !std::isfinite(value)) {
      throw UsageError("--param: expected NAME=NUMBER, got '" + item + "'");
    }
    params[item.substr(0, eq)] = value;
  }
  return params;
}

}  // namespace

Runner add_plan_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("plan", "Plan a collision-free path from start to goal");
  struct Args {
    MapArguments map;
    std::string start;
    std::string goal;
    std::string planner = "astar";
    double radius = 0.5;
    std::string unknown = "occupied";
    double budget_ms = 10'000.0;
    std::int64_t max_expansions = std::numeric_limits<std::int64_t>::max();
    double snap = 0.0;
    bool json = false;
    std::string output;
    std::string simplify = path::to_string(pipeline::RouteOptions{}.simplification);
    bool trajectory = false;
    double vmax = 2.0;
    double amax = 2.0;
    double rate = 100.0;
    std::string traj_out;
    std::string vehicle;
    double prefer_extra = 0.3;
    std::string view;
    double push_away = 0.0;
    std::uint64_t seed = 1;
    std::vector<std::string> params;
    double push_lengthen = path::PushAwayOptions{}.max_lengthening;
  };
  auto args = std::make_shared<Args>();
  args->map.add_to(*cmd);
  cmd->add_option("--start", args->start, "Start X,Y,Z (world, m)")->required();
  cmd->add_option("--goal", args->goal, "Goal X,Y,Z (world, m)")->required();
  std::string names;
  for (const auto& n : plan::planner_names()) names += (names.empty() ? "" : "|") + n;
  cmd->add_option("--planner", args->planner, names)->capture_default_str();
  cmd->add_option("--radius", args->radius, "Safety radius (m) every point of the path keeps")
      ->capture_default_str();
  cmd->add_option("--unknown", args->unknown, "Unknown space counts as: occupied|free")
      ->capture_default_str();
  cmd->add_option("--budget-ms", args->budget_ms, "Search time budget (ms)")->capture_default_str();
  cmd->add_option("--max-expansions", args->max_expansions, "Search expansion budget");
  cmd->add_option(
         "--snap", args->snap,
         "Move a blocked start/goal to the nearest traversable voxel within this distance (m)")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "One JSON document on stdout");
  cmd->add_option("-o,--output", args->output, "Also write the JSON result to this file");
  cmd->add_option("--simplify", args->simplify, "Post-processing: none|collinear|shortcut|taut")
      ->capture_default_str();
  cmd->add_flag("--trajectory", args->trajectory,
                "Fit a minimum-snap trajectory within the vehicle's limits and the radius");
  cmd->add_option("--vmax", args->vmax, "Trajectory speed limit (m/s)")->capture_default_str();
  cmd->add_option("--amax", args->amax, "Trajectory acceleration limit (m/s²)")
      ->capture_default_str();
  cmd->add_option("--rate", args->rate, "Setpoint rate for --traj-out (Hz)")->capture_default_str();
  cmd->add_option("--traj-out", args->traj_out,
                  "Write setpoints t,x,y,z,vx,vy,vz,ax,ay,az,yaw as CSV");
  cmd->add_option("--vehicle", args->vehicle, "Vehicle YAML (default: the AscTec Firefly)");
  cmd->add_option(
         "--prefer-extra", args->prefer_extra,
         "With --trajectory: first plan with this much more clearance (m), else at --radius")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Seed of the sampling planners (ompl-*)")
      ->capture_default_str();
  cmd->add_option("--param", args->params,
                  "Planner parameter NAME=VALUE (repeatable; e.g. range_m=2 for ompl-rrtstar)");
  cmd->add_option(
      "--push-away", args->push_away,
      "After simplifying, move waypoints toward this preferred clearance (m, > radius)");
  cmd->add_option("--push-max-lengthen", args->push_lengthen,
                  "Length increase --push-away may cost, as a fraction of the path's length")
      ->capture_default_str();
  cmd->add_option("--view", args->view,
                  "Also write a self-contained 3D HTML view of the map, path and trajectory");

  return [args] {
    const auto command_started = std::chrono::steady_clock::now();  // --budget-ms counts set-up
    const Eigen::Vector3d start = parse_point(args->start, "--start");
    const Eigen::Vector3d goal = parse_point(args->goal, "--goal");
    const map::UnknownPolicy policy = parse_unknown_policy(args->unknown);
    check_range(args->radius, "--radius", 0.0, 100.0, "m");
    check_range(args->push_away, "--push-away", 0.0, 100.0, "m");
    if (args->push_away > 0.0 && args->push_away <= args->radius) {
      throw UsageError("--push-away: the preferred clearance must be a number above --radius");
    }
    check_range(args->push_lengthen, "--push-max-lengthen", 0.0, 10.0);
    check_positive(args->budget_ms, "--budget-ms", 1e7, "ms");
    check_count(args->max_expansions, "--max-expansions", 1,
                std::numeric_limits<std::int64_t>::max());
    check_range(args->snap, "--snap", 0.0, 100.0, "m");
    check_range(args->prefer_extra, "--prefer-extra", 0.0, 100.0, "m");
    // The trajectory's duration, and so its fitting time, grows as 1 / vmax: a floor keeps it
    // bounded (0.05 m/s crosses a 1 km map in under 6 h of flight time).
    check_range(args->vmax, "--vmax", 0.05, 100.0, "m/s");
    check_range(args->amax, "--amax", 0.05, 100.0, "m/s²");
    check_range(args->rate, "--rate", 1.0, 10'000.0, "Hz");
    pipeline::RouteOptions options;
    options.planner = args->planner;
    options.radius_m = args->radius;
    options.budget_ms = args->budget_ms;
    options.max_expansions = args->max_expansions;
    options.snap_m = args->snap;
    options.seed = args->seed;
    if (!path::parse_simplification(args->simplify, options.simplification)) {
      throw UsageError("--simplify: expected none, collinear, shortcut or taut, got '" +
                       args->simplify + "'");
    }
    options.push_away_m = args->push_away;
    options.push_max_lengthening = args->push_lengthen;
    options.trajectory = args->trajectory;
    options.prefer_extra_m = args->prefer_extra;
    options.max_speed_m_s = args->vmax;
    options.max_acceleration_m_s2 = args->amax;
    options.rate_hz = args->rate;
    options.params = parse_planner_params(args->params);
    pipeline::validate(options);
    if (!args->vehicle.empty()) options.vehicle = load_vehicle(args->vehicle);
    const map::LoadedMap loaded = map::load_map(args->map.path, args->map.options());
    // Loading and the distance field are charged to the time budget, each checked as it ends
    // (neither can be interrupted, so a budget shorter than the load overshoots by the load
    // alone); the planner's own preparation is charged inside plan().
    const auto setup_exhausted = [&](const char* stage) -> std::optional<pipeline::Route> {
      const double setup_ms = milliseconds_since(command_started);
      if (setup_ms < args->budget_ms) return std::nullopt;
      std::ostringstream why;
      why << std::fixed << std::setprecision(1) << "time budget of " << args->budget_ms
          << " ms spent on set-up (" << stage << " took " << setup_ms << " ms)";
      pipeline::Route exhausted;
      exhausted.planner = args->planner;
      exhausted.radius_m = args->radius;
      exhausted.plan.status = plan::PlanStatus::kBudgetExhausted;
      exhausted.plan.reason = why.str();
      return exhausted;
    };
    std::optional<pipeline::Route> early = setup_exhausted("loading the map");
    std::optional<map::DistanceField> field;
    if (!early) {
      field.emplace(loaded.grid, policy);
      early = setup_exhausted("loading the map and its distance field");
    }
    pipeline::Route route;
    if (early) {
      route = std::move(*early);
    } else {
      options.budget_ms = args->budget_ms - milliseconds_since(command_started);
      route = pipeline::plan_route(*field, start, goal, options);
    }
    const plan::PlanResult& result = route.plan;
    const nlohmann::json out = pipeline::to_json(route);

    int trajectory_exit = kOk;
    Outputs files({args->map.path, args->vehicle});  // written together at the end
    std::vector<view::TrajectorySample> view_trajectory;
    if (route.trajectory) {
      const traj::TrajectoryResult& t = *route.trajectory;
      if (t.status != traj::TrajectoryStatus::kOk) {
        std::cerr << "mavnav plan: trajectory " << traj::to_string(t.status) << ": " << t.reason
                  << '\n';
        trajectory_exit = kNoResult;
      } else {
        if (!args->traj_out.empty()) {
          std::ostringstream csv;
          traj::write_setpoints_csv(csv, t.trajectory, args->rate);
          files.add("--traj-out", args->traj_out, csv.str());
        }
        if (!args->view.empty()) {
          // The view reads the setpoints through the same CSV a user would hand `mavnav view`.
          std::stringstream csv;
          traj::write_setpoints_csv(csv, t.trajectory, args->rate);
          view_trajectory = view::read_trajectory_csv(csv, "trajectory");
        }
        if (!args->json) {
          std::cout << std::fixed << std::setprecision(3) << "trajectory: " << t.metrics.duration_s
                    << " s, max speed " << t.metrics.max_speed_m_s << " m/s, min clearance "
                    << t.metrics.min_clearance_m << " m, " << t.metrics.resolves << " re-solves\n";
        }
      }
    }
    if (!args->output.empty()) files.add("--output", args->output, out.dump(2) + "\n");
    if (!args->view.empty()) {
      std::stringstream record_json(out.dump());
      const view::PlanRecord record = view::read_plan_json(record_json, "plan");
      view::ViewScene scene;
      scene.title = std::filesystem::path(args->map.path).filename().string() + " — " +
                    args->planner + " plan";
      scene.path = record.waypoints;
      scene.safety_radius_m = args->radius;
      scene.metrics = view::plan_metrics(record);
      scene.trajectory = view_trajectory;
      for (auto& m : view::trajectory_metrics(view_trajectory)) scene.metrics.push_back(m);
      std::ostringstream page;
      view::write_view_html(page, loaded.grid, scene, view::load_viewer_assets(viewer_dir()));
      files.add("--view", args->view, page.str());
    }
    files.commit();
    if (!args->view.empty() && !args->json) std::cout << "view: " << args->view << '\n';
    if (args->json) {
      print_json(out);
    } else if (result.status == plan::PlanStatus::kOk) {
      std::cout << std::fixed << std::setprecision(3) << args->planner << ": "
                << result.waypoints.size() << " waypoints, length " << result.length_m
                << " m, min clearance " << result.min_clearance_m << " m (radius " << args->radius
                << " m), " << result.stats.expanded << " expansions, " << result.stats.plan_ms
                << " ms\n";
    }
    if (result.status != plan::PlanStatus::kOk) {
      std::cerr << "mavnav plan: " << plan::to_string(result.status) << ": " << result.reason
                << '\n';
    }
    return result.status == plan::PlanStatus::kOk ? trajectory_exit : exit_code_for(result.status);
  };
}

}  // namespace mavnav::cli
