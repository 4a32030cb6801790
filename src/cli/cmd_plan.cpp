// `mavnav plan MAP --start X,Y,Z --goal X,Y,Z`: one path through the map.
#include <fstream>
#include <iomanip>
#include <iostream>

#include "common.hpp"
#include "mavnav/plan/planner.hpp"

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

nlohmann::json plan_to_json(const plan::PlanResult& r, const std::string& planner, double radius) {
  nlohmann::json out = {
      {"status", plan::to_string(r.status)}, {"planner", planner}, {"radius_m", radius}};
  if (r.status != plan::PlanStatus::kOk) out["reason"] = r.reason;
  out["length_m"] = r.length_m;
  out["min_clearance_m"] = finite_or_null(r.min_clearance_m);
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : r.waypoints) points.push_back({p.x(), p.y(), p.z()});
  out["waypoints"] = points;
  out["stats"] = {{"expanded", r.stats.expanded}, {"plan_ms", r.stats.plan_ms}};
  return out;
}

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
  return [args, names] {
    const Eigen::Vector3d start = parse_point(args->start, "--start");
    const Eigen::Vector3d goal = parse_point(args->goal, "--goal");
    const map::UnknownPolicy policy = parse_unknown_policy(args->unknown);
    if (!std::isfinite(args->radius) || args->radius < 0.0) {
      throw UsageError("--radius: must be a finite number >= 0");
    }
    if (!std::isfinite(args->budget_ms) || args->budget_ms <= 0.0) {
      throw UsageError("--budget-ms: must be a positive number");
    }
    const map::LoadedMap loaded = map::load_map(args->map.path, args->map.options());
    const map::DistanceField field(loaded.grid, policy);
    auto planner = plan::make_planner(args->planner, field);
    if (!planner)
      throw UsageError("--planner: unknown planner '" + args->planner + "' (" + names + ")");
    plan::PlanRequest request;
    request.start = start;
    request.goal = goal;
    request.radius_m = args->radius;
    request.unknown = policy;
    request.budget.time_ms = args->budget_ms;
    request.budget.max_expansions = args->max_expansions;
    request.snap_distance_m = args->snap;
    const plan::PlanResult result = planner->plan(request);
    const nlohmann::json out = plan_to_json(result, args->planner, args->radius);
    if (!args->output.empty()) {
      std::ofstream file(args->output);
      if (!file) throw UsageError("-o: cannot write " + args->output);
      file << out.dump(2) << '\n';
    }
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
    return exit_code_for(result.status);
  };
}

}  // namespace mavnav::cli
