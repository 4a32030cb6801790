// `mavnav bench scen FILE.3dscen`: a Moving AI 3D scenario set against its published optima.
#include <unistd.h>

#include <algorithm>
#include <iomanip>
#include <iostream>

#include "common.hpp"
#include "mavnav/plan/planner.hpp"
#include "mavnav/plan/scenario.hpp"

namespace mavnav::cli {

Runner add_bench_command(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Benchmarks: scenario sets");
  bench->require_subcommand(1);
  auto* scen = bench->add_subcommand("scen", "Run a Moving AI .3dscen file at radius 0");
  struct Args {
    std::string file;
    std::string planner = "astar";
    int every = 1;
    bool json = false;
    double tolerance = 1e-6;
    double budget_ms = 60'000.0;
  };
  auto args = std::make_shared<Args>();
  scen->add_option("FILE", args->file, "Moving AI scenario file (.3dscen)")->required();
  scen->add_option("--planner", args->planner, "Planner")->capture_default_str();
  scen->add_option("--every", args->every, "Run every K-th scenario")->capture_default_str();
  scen->add_option("--tolerance", args->tolerance, "Relative tolerance on the optimum")
      ->capture_default_str();
  scen->add_option("--budget-ms", args->budget_ms, "Time budget per scenario (ms)")
      ->capture_default_str();
  scen->add_flag("--json", args->json, "One JSON document on stdout");
  return [args] {
    if (args->every < 1) throw UsageError("--every: must be >= 1");
    const plan::ScenarioFile file = plan::load_movingai_scenarios(args->file);
    const auto load_start = std::chrono::steady_clock::now();
    const map::LoadedMap loaded = map::load_map(file.map_path);
    const map::DistanceField field(loaded.grid, map::UnknownPolicy::kOccupied);
    const double setup_ms = milliseconds_since(load_start);
    auto planner = plan::make_planner(args->planner, field);
    if (!planner) throw UsageError("--planner: unknown planner '" + args->planner + "'");
    const bool any_angle = false;  // grid planners: lengths must match the optimum
    nlohmann::json rows = nlohmann::json::array();
    std::vector<double> times;
    std::int64_t matched = 0;
    std::int64_t expanded = 0;
    double worst = 0.0;
    const bool progress = isatty(STDERR_FILENO) != 0;
    const std::size_t total = (file.scenarios.size() + args->every - 1) / args->every;
    std::size_t done = 0;
    for (std::size_t i = 0; i < file.scenarios.size(); i += args->every) {
      const plan::Scenario& s = file.scenarios[i];
      plan::PlanRequest request;
      request.start = s.start;
      request.goal = s.goal;
      request.radius_m = 0.0;
      request.budget.time_ms = args->budget_ms;
      const plan::PlanResult r = planner->plan(request);
      const double error =
          s.optimal_length > 0.0 ? (r.length_m - s.optimal_length) / s.optimal_length : r.length_m;
      const bool ok = r.status == plan::PlanStatus::kOk &&
                      (any_angle ? error <= args->tolerance : std::abs(error) <= args->tolerance);
      matched += ok ? 1 : 0;
      if (r.status == plan::PlanStatus::kOk) worst = std::max(worst, std::abs(error));
      times.push_back(r.stats.plan_ms);
      expanded += r.stats.expanded;
      rows.push_back({{"index", i},
                      {"expected_m", s.optimal_length},
                      {"length_m", r.length_m},
                      {"status", plan::to_string(r.status)},
                      {"plan_ms", r.stats.plan_ms},
                      {"expanded", r.stats.expanded}});
      ++done;
      if (progress && (done % 50 == 0 || done == total)) {
        std::cerr << "\r" << done << "/" << total << " scenarios" << std::flush;
      }
    }
    if (progress) std::cerr << '\n';
    std::vector<double> sorted = times;
    std::sort(sorted.begin(), sorted.end());
    double total_ms = 0.0;
    for (const double t : times) total_ms += t;
    const double median = sorted.empty() ? 0.0 : sorted[sorted.size() / 2];
    nlohmann::json summary = {
        {"file", args->file},
        {"planner", args->planner},
        {"scenarios", times.size()},
        {"matched", matched},
        {"worst_relative_error", worst},
        {"total_ms", total_ms},
        {"median_ms", median},
        {"setup_ms", setup_ms},
        {"expansions", expanded},
        {"expansions_per_s", total_ms > 0 ? expanded / (total_ms / 1e3) : 0.0}};
    if (args->json) {
      print_json({{"summary", summary}, {"scenarios", rows}});
    } else {
      std::cout << std::setprecision(6) << args->planner << " on " << args->file << ": " << matched
                << "/" << times.size() << " optimal (worst relative error " << worst << "), total "
                << total_ms << " ms, median " << median << " ms, "
                << summary["expansions_per_s"].get<double>() / 1e6 << " M expansions/s\n";
    }
    return matched == static_cast<std::int64_t>(times.size()) ? int{kOk} : int{kNoResult};
  };
}

}  // namespace mavnav::cli
