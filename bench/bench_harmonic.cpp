// The harmonic planner against astar and theta (issue 23), one run: success, length ratio to
// astar, minimum and mean clearance (path::measure), solve time and the harmonic field's memory,
// on the bundled power plant (r = 0.5 m, random connected pairs 6–8 m apart) and Moving AI
// Simple (r = 0, scenarios from the file's first half); then sweeps and solve time against grid
// size on open boxes, written as an SVG. A plain program (not Google Benchmark): every number is
// one solve, printed as a Markdown table.
//   mavnav_bench_harmonic [svg-out]   (default docs/benchmarks/harmonic_scaling.svg)
// The safeguard comparison (issue 23): t4.3 flown by `mavnav` and `classic` with no potential
// field, the local one and the harmonic one, under seeded Ornstein–Uhlenbeck gusts (no mean wind,
// σ per axis as given, 2 s correlation) as the tracking disturbance:
//   mavnav_bench_harmonic safeguard GUST_SIGMA_M_S SEEDS
// "No local minima, checked": wherever astar finds a path, does harmonic? Moving AI maps at r = 0
// (scenarios evenly spread over the first tenth of each file, the short ones) and real OctoMaps
// at their suite radius (random connected pairs 3–5 m apart, seed 23), harmonic with a time budget:
//   mavnav_bench_harmonic minima DATA_DIR PER_MAP BUDGET_MS [COARSE_LEVELS]
// (COARSE_LEVELS: HarmonicSettings::coarse_levels, default 6; 0 is the plain solve.)
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "mavnav/map/distance_field.hpp"
#include "mavnav/map/generate.hpp"
#include "mavnav/map/map_io.hpp"
#include "mavnav/path/simplify.hpp"
#include "mavnav/pipeline/flight.hpp"
#include "mavnav/pipeline/harmonic_guidance.hpp"
#include "mavnav/plan/grid_search.hpp"
#include "mavnav/plan/harmonic.hpp"
#include "mavnav/plan/planner.hpp"
#include "mavnav/plan/scenario.hpp"

namespace {

using namespace mavnav;
using map::Index3;

struct Query {
  Eigen::Vector3d start;
  Eigen::Vector3d goal;
};

struct Tally {
  int ok = 0;
  int total = 0;
  double ratio_sum = 0.0;
  double shortcut_ratio_sum = 0.0;
  double min_clearance = 1e9;
  double mean_clearance_sum = 0.0;
  double ms_sum = 0.0;
  double replan_ms_sum = 0.0;
  double field_mb_max = 0.0;
  int streamlines = 0;
};

plan::PlanRequest make_request(const Query& q, double r) {
  plan::PlanRequest p;
  p.start = q.start;
  p.goal = q.goal;
  p.radius_m = r;
  p.budget.time_ms = 60'000.0;
  return p;
}

void run_map(const std::string& name, const map::DistanceField& field,
             const std::vector<Query>& queries, double r) {
  const std::vector<std::string> planners = {"astar", "theta", "harmonic"};
  std::vector<std::unique_ptr<plan::Planner>> made;
  for (const auto& p : planners) made.push_back(plan::make_planner(p, field));
  std::vector<Tally> tally(planners.size());
  for (const Query& q : queries) {
    const plan::PlanRequest request = make_request(q, r);
    double astar_length = 0.0;
    for (std::size_t k = 0; k < planners.size(); ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      const plan::PlanResult result = made[k]->plan(request);
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      Tally& t = tally[k];
      ++t.total;
      if (result.status != plan::PlanStatus::kOk) {
        std::printf("  %s %s: %s (%s)\n", name.c_str(), planners[k].c_str(),
                    plan::to_string(result.status), result.reason.c_str());
        continue;
      }
      if (!path::verify(result.waypoints, q.start, q.goal, field, r).empty()) {
        std::printf("  %s %s: UNVERIFIED PATH\n", name.c_str(), planners[k].c_str());
        continue;
      }
      if (k == 0) astar_length = result.length_m;
      const path::PathMetrics m = path::measure(result.waypoints, field);
      const path::Path shortened = path::shortcut(result.waypoints, field, r);
      ++t.ok;
      t.ratio_sum += result.length_m / astar_length;
      t.shortcut_ratio_sum += plan::path_length(shortened) / astar_length;
      t.min_clearance = std::min(t.min_clearance, m.min_clearance_m);
      t.mean_clearance_sum += m.mean_clearance_m;
      t.ms_sum += ms;
      if (planners[k] == "harmonic") {
        auto& h = static_cast<plan::HarmonicPlanner&>(*made[k]);
        const auto& report = h.last_report();
        t.streamlines += report.streamline ? 1 : 0;
        t.field_mb_max = std::max(t.field_mb_max, (double(report.window_voxels) *
                                                       sizeof(plan::HarmonicPlanner::Potential) +
                                                   4.0 * double(report.solved_voxels)) /
                                                      double(1 << 20));
        // The same goal from the start again: the cached solution, descent only.
        const auto t1 = std::chrono::steady_clock::now();
        const plan::PlanResult again = h.plan(request);
        t.replan_ms_sum +=
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1)
                .count();
        if (again.stats.expanded != 0 || again.waypoints != result.waypoints) {
          std::printf("  %s harmonic: cached re-plan differs\n", name.c_str());
        }
      }
    }
  }
  for (std::size_t k = 0; k < planners.size(); ++k) {
    const Tally& t = tally[k];
    const double n = std::max(1, t.ok);
    std::printf("| %s | %s | %d/%d | %s | %.3f | %.3f | %.2f | %.2f | %.1f | %s | %s |\n",
                name.c_str(), planners[k].c_str(), t.ok, t.total,
                planners[k] == "harmonic" ? std::to_string(t.streamlines).c_str() : "–",
                t.ratio_sum / n, t.shortcut_ratio_sum / n, t.min_clearance,
                t.mean_clearance_sum / n, t.ms_sum / n,
                planners[k] == "harmonic" ? std::to_string(t.replan_ms_sum / n).c_str() : "–",
                planners[k] == "harmonic" ? std::to_string(t.field_mb_max).c_str() : "–");
  }
}

std::vector<Query> power_plant_queries(const map::DistanceField& field, double r, int wanted) {
  plan::GridSearch search(field);
  const plan::Traversability& trav = search.traversability(r);
  const map::VoxelGrid& grid = field.grid();
  SplitMix64 rng(23);
  std::vector<Query> out;
  for (int draw = 0; draw < 1'000'000 && static_cast<int>(out.size()) < wanted; ++draw) {
    const Index3 s(rng.integer(0, grid.size().x() - 1), rng.integer(0, grid.size().y() - 1),
                   rng.integer(0, grid.size().z() - 1));
    const Index3 t = s + Index3(rng.integer(-32, 32), rng.integer(-32, 32), rng.integer(-32, 32));
    if (!grid.contains(t)) continue;
    const double d = (grid.centre(t) - grid.centre(s)).norm();
    if (d < 6.0 || d > 8.0) continue;
    const std::int32_t c = trav.component[search.padded_index(s)];
    if (c == 0 || trav.component[search.padded_index(t)] != c) continue;
    out.push_back({grid.centre(s), grid.centre(t)});
  }
  return out;
}

struct ScalingPoint {
  std::int64_t voxels = 0;
  std::int64_t sweeps = 0;
  double ms = 0.0;
};

void write_svg(const std::string& path, const std::vector<ScalingPoint>& points) {
  const double width = 640;
  const double height = 400;
  const double left = 70;
  const double right = 70;
  const double top = 30;
  const double bottom = 50;
  double xmin = 1e300, xmax = 0, smin = 1e300, smax = 0, tmin = 1e300, tmax = 0;
  for (const auto& p : points) {
    xmin = std::min(xmin, double(p.voxels));
    xmax = std::max(xmax, double(p.voxels));
    smin = std::min(smin, double(p.sweeps));
    smax = std::max(smax, double(p.sweeps));
    tmin = std::min(tmin, p.ms);
    tmax = std::max(tmax, p.ms);
  }
  const auto lx = [&](double v) {
    return left + (std::log10(v) - std::log10(xmin)) / (std::log10(xmax) - std::log10(xmin)) *
                      (width - left - right);
  };
  const auto ly = [&](double v, double lo, double hi) {
    return height - bottom -
           (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo)) *
               (height - top - bottom);
  };
  std::ofstream out(path);
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"" << width / 2
      << "\" y=\"18\" text-anchor=\"middle\">harmonic: Gauss–Seidel sweeps (blue) and solve time "
         "(red) against solved voxels, open cubes, log–log</text>\n"
      << "<line x1=\"" << left << "\" y1=\"" << height - bottom << "\" x2=\"" << width - right
      << "\" y2=\"" << height - bottom << "\" stroke=\"black\"/>\n"
      << "<line x1=\"" << left << "\" y1=\"" << top << "\" x2=\"" << left << "\" y2=\""
      << height - bottom << "\" stroke=\"blue\"/>\n"
      << "<line x1=\"" << width - right << "\" y1=\"" << top << "\" x2=\"" << width - right
      << "\" y2=\"" << height - bottom << "\" stroke=\"red\"/>\n";
  std::string sweeps_line;
  std::string time_line;
  for (const auto& p : points) {
    const double x = lx(double(p.voxels));
    const double ys = ly(double(p.sweeps), smin, smax);
    const double yt = ly(p.ms, tmin, tmax);
    sweeps_line += std::to_string(x) + "," + std::to_string(ys) + " ";
    time_line += std::to_string(x) + "," + std::to_string(yt) + " ";
    out << "<circle cx=\"" << x << "\" cy=\"" << ys << "\" r=\"3\" fill=\"blue\"/>\n"
        << "<circle cx=\"" << x << "\" cy=\"" << yt << "\" r=\"3\" fill=\"red\"/>\n"
        << "<text x=\"" << x << "\" y=\"" << height - bottom + 16 << "\" text-anchor=\"middle\">"
        << p.voxels << "</text>\n"
        << "<text x=\"" << left - 6 << "\" y=\"" << ys + 4
        << "\" text-anchor=\"end\" fill=\"blue\">" << p.sweeps << "</text>\n"
        << "<text x=\"" << width - right + 6 << "\" y=\"" << yt + 4 << "\" fill=\"red\">"
        << static_cast<long>(std::lround(p.ms)) << " ms</text>\n";
  }
  out << "<polyline fill=\"none\" stroke=\"blue\" points=\"" << sweeps_line << "\"/>\n"
      << "<polyline fill=\"none\" stroke=\"red\" points=\"" << time_line << "\"/>\n"
      << "<text x=\"" << width / 2 << "\" y=\"" << height - 10
      << "\" text-anchor=\"middle\">solved voxels (cube n³, start and goal at opposite "
         "corners, window = whole grid, tolerance 1e-5)</text>\n"
      << "</svg>\n";
}

struct SafeguardFlight {
  int collisions = 0;
  double min_leg_clearance = 0.0;  // over the legs (take-off excluded)
  double points = 0.0;
  int settled = 0;
  double settling_s = 0.0;
  double transit_kj = 0.0;
  std::int64_t near_rows = 0;      // log rows within the field's influence
  std::int64_t answered_rows = 0;  // of those, where the harmonic field has a direction
};

int run_safeguard(double gust_sigma, int seeds) {
  sim::Mission mission = sim::make_task("t4.3");
  mission.wind.mean_m_s.setZero();
  mission.wind.gust_sigma_m_s = gust_sigma;
  const std::filesystem::path root = MAVNAV_SOURCE_DIR;
  const pipeline::MissionWorld world(mission, root);
  const auto t0 = std::chrono::steady_clock::now();
  const auto guidance =
      std::make_shared<const pipeline::HarmonicGuidance>(mission, world.planning());
  std::printf("harmonic fields (coarse voxel %.2f m), %.1f s:\n",
              guidance->coarse_grid().resolution(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  for (const auto& leg : guidance->legs()) {
    std::printf("  solved %d, %ld sweeps, %ld voxels, %.0f ms %s\n", leg.solved ? 1 : 0,
                static_cast<long>(leg.sweeps), static_cast<long>(leg.solved_voxels), leg.solve_ms,
                leg.reason.c_str());
  }
  const std::vector<std::string> pipelines = {"mavnav", "classic"};
  const std::vector<std::string> modes = {"none", "local", "harmonic"};
  const std::size_t total = pipelines.size() * modes.size() * static_cast<std::size_t>(seeds);
  std::vector<SafeguardFlight> flights(total);
  const double influence = sim::SafeguardOptions{}.influence_m;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, total, 1), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const std::size_t p = i / (modes.size() * seeds);
      const std::size_t m = (i / seeds) % modes.size();
      pipeline::FlightOptions options;
      options.pipeline = pipelines[p];
      options.seed = 1 + i % seeds;
      options.potential_field = m > 0;
      options.harmonic_potential_field = m == 2;
      options.harmonic_guidance = guidance;
      const pipeline::Flight flight = pipeline::fly(mission, world, options);
      const sim::MissionResult& r = flight.result;
      SafeguardFlight& f = flights[i];
      f.collisions = static_cast<int>(r.collisions.size());
      f.min_leg_clearance = 1e9;
      for (const auto& leg : r.legs)
        f.min_leg_clearance = std::min(f.min_leg_clearance, leg.min_clearance_m);
      f.points = r.score.total_points;
      for (const auto& w : r.score.waypoints) {
        f.settled += w.settled ? 1 : 0;
        f.settling_s += w.settling_time_s;
      }
      for (const auto& leg : r.legs) f.transit_kj += leg.transit_energy_j / 1000.0;
      for (const auto& row : r.log) {
        if (row.waypoint < 0 || world.truth()->clearance(row.estimated_position) >= influence)
          continue;
        ++f.near_rows;
        f.answered_rows += guidance->direction(row.waypoint, row.estimated_position) ? 1 : 0;
      }
    }
  });
  std::printf(
      "\n| pipeline | potential field | collisions (flights) | min leg clearance m (mean over "
      "flights) | points mean | settled | Σ settling s | transit kJ | log rows within 0.75 m | "
      "harmonic answered |\n|---|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t p = 0; p < pipelines.size(); ++p) {
    for (std::size_t m = 0; m < modes.size(); ++m) {
      int collisions = 0, collided = 0, settled = 0;
      double min_c = 1e9, mean_c = 0, points = 0, settling = 0, transit = 0;
      std::int64_t near = 0, answered = 0;
      for (int s = 0; s < seeds; ++s) {
        const SafeguardFlight& f = flights[(p * modes.size() + m) * seeds + s];
        collisions += f.collisions;
        collided += f.collisions > 0 ? 1 : 0;
        min_c = std::min(min_c, f.min_leg_clearance);
        mean_c += f.min_leg_clearance / seeds;
        points += f.points / seeds;
        settled += f.settled;
        settling += f.settling_s / seeds;
        transit += f.transit_kj / seeds;
        near += f.near_rows;
        answered += f.answered_rows;
      }
      std::printf(
          "| %s | %s | %d (%d) | %.3f (%.3f) | %.2f | %d/%d | %.2f | %.2f | %ld | %s |\n",
          pipelines[p].c_str(), modes[m].c_str(), collisions, collided, min_c, mean_c, points,
          settled, 4 * seeds, settling, transit, static_cast<long>(near),
          m == 2 ? (std::to_string(near > 0 ? 100 * answered / near : 0) + " %").c_str() : "–");
    }
  }
  return 0;
}

struct MinimaTally {
  int astar_ok = 0;
  int harmonic_ok = 0;
  int no_path = 0;
  int budget = 0;
  int other = 0;
  double ms_sum = 0.0;
  double sweeps_sum = 0.0;  // finest-level sweeps of the converged solves
  double coarse_sweeps_sum = 0.0;
  double updates_sum = 0.0;  // voxel updates (all levels) of the converged solves
};

// The cascade's coarse levels for the minima run (its optional last argument; 0 = the plain solve).
int minima_coarse_levels = plan::HarmonicSettings{}.coarse_levels;

void minima_map(const std::string& name, const map::DistanceField& field,
                const std::vector<Query>& queries, double r, double budget_ms) {
  auto astar = plan::make_planner("astar", field);
  plan::HarmonicSettings settings;
  settings.coarse_levels = minima_coarse_levels;
  plan::HarmonicPlanner harmonic(field, settings);
  MinimaTally t;
  for (const Query& q : queries) {
    plan::PlanRequest request = make_request(q, r);
    if (astar->plan(request).status != plan::PlanStatus::kOk) continue;
    ++t.astar_ok;
    request.budget.time_ms = budget_ms;
    const plan::PlanResult h = harmonic.plan(request);
    t.ms_sum += h.stats.plan_ms;
    if (h.status == plan::PlanStatus::kOk &&
        path::verify(h.waypoints, q.start, q.goal, field, r).empty()) {
      ++t.harmonic_ok;
      t.sweeps_sum += double(harmonic.last_report().sweeps);
      t.coarse_sweeps_sum += double(harmonic.last_report().coarse_sweeps);
      t.updates_sum += double(harmonic.last_report().updates);
    } else if (h.status == plan::PlanStatus::kNoPath) {
      ++t.no_path;
      std::printf("  %s: NO PATH where astar has one: %s\n", name.c_str(), h.reason.c_str());
    } else if (h.status == plan::PlanStatus::kBudgetExhausted) {
      ++t.budget;
      std::printf("  %s: %s\n", name.c_str(), h.reason.c_str());
    } else {
      ++t.other;
      std::printf("  %s: %s %s\n", name.c_str(), plan::to_string(h.status), h.reason.c_str());
    }
  }
  const double ok = std::max(1, t.harmonic_ok);
  std::printf("| %s | %.2f | %zu | %d | %d | %d | %d | %d | %.0f | %.0f | %.0f | %.3g |\n",
              name.c_str(), r, queries.size(), t.astar_ok, t.harmonic_ok, t.no_path, t.budget,
              t.other, t.ms_sum / std::max(1, t.astar_ok), t.sweeps_sum / ok,
              t.coarse_sweeps_sum / ok, t.updates_sum / ok);
  std::fflush(stdout);
}

std::vector<Query> connected_pairs(const map::DistanceField& field, double r, int wanted,
                                   double min_m, double max_m) {
  plan::GridSearch search(field);
  const plan::Traversability& trav = search.traversability(r);
  const map::VoxelGrid& grid = field.grid();
  const int reach = static_cast<int>(std::ceil(max_m / grid.resolution()));
  SplitMix64 rng(23);
  std::vector<Query> out;
  for (int draw = 0; draw < 2'000'000 && static_cast<int>(out.size()) < wanted; ++draw) {
    const Index3 s(rng.integer(0, grid.size().x() - 1), rng.integer(0, grid.size().y() - 1),
                   rng.integer(0, grid.size().z() - 1));
    const Index3 t = s + Index3(rng.integer(-reach, reach), rng.integer(-reach, reach),
                                rng.integer(-reach, reach));
    if (!grid.contains(t)) continue;
    const double d = (grid.centre(t) - grid.centre(s)).norm();
    if (d < min_m || d > max_m) continue;
    const std::int32_t c = trav.component[search.padded_index(s)];
    if (c == 0 || trav.component[search.padded_index(t)] != c) continue;
    out.push_back({grid.centre(s), grid.centre(t)});
  }
  return out;
}

int run_minima(const std::filesystem::path& data, int per_map, double budget_ms) {
  std::printf("coarse levels %d\n\n", minima_coarse_levels);
  std::printf(
      "| map | r m | queries | astar ok | harmonic ok | harmonic no_path | harmonic "
      "budget_exhausted | other | harmonic mean ms | sweeps (ok) | coarse sweeps (ok) | updates "
      "(ok) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const char* name : {"Simple", "Complex", "DA1", "BC1"}) {
    const auto scen = data / "movingai3d" / (std::string(name) + ".3dmap.3dscen");
    if (!std::filesystem::exists(scen)) continue;
    const plan::ScenarioFile file = plan::load_movingai_scenarios(scen);
    const map::LoadedMap loaded = map::load_map(file.map_path);
    const map::DistanceField field(loaded.grid, map::UnknownPolicy::kOccupied);
    std::vector<Query> queries;
    const std::size_t tenth = file.scenarios.size() / 10;
    for (int k = 0; k < per_map; ++k) {
      const auto& s = file.scenarios[static_cast<std::size_t>(k) * tenth / per_map];
      queries.push_back({s.start, s.goal});
    }
    minima_map(std::string("Moving AI ") + name, field, queries, 0.0, budget_ms);
  }
  const std::vector<std::pair<std::string, double>> real = {
      {"euroc_power_plant_2015.bt", 0.5},
      {"euroc_power_plant_2014.bt", 0.5},
      {"asl_forest0.bt", 0.3},
      {"fr_078_tidyup.bt", 0.3},
      {"fr_079_corridor.bt", 0.3},
      {"upo_catec.bt", 0.5},
      {"euroc_stage2_leoc6_mavsaver.bt", 0.3}};
  for (const auto& [file, r] : real) {
    const auto path = data / "octomaps" / file;
    if (!std::filesystem::exists(path)) continue;
    const map::LoadedMap loaded = map::load_map(path);
    const map::DistanceField field(loaded.grid, map::UnknownPolicy::kOccupied);
    minima_map(file, field, connected_pairs(field, r, per_map, 3.0, 5.0), r, budget_ms);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "minima") {
    if (argc != 5 && argc != 6) {
      std::fprintf(stderr,
                   "usage: mavnav_bench_harmonic minima DATA_DIR PER_MAP BUDGET_MS "
                   "[COARSE_LEVELS]\n");
      return 2;
    }
    if (argc > 5) minima_coarse_levels = std::stoi(argv[5]);
    return run_minima(argv[2], std::stoi(argv[3]), std::stod(argv[4]));
  }
  if (argc > 1 && std::string(argv[1]) == "safeguard") {
    if (argc != 4) {
      std::fprintf(stderr, "usage: mavnav_bench_harmonic safeguard GUST_SIGMA_M_S SEEDS\n");
      return 2;
    }
    return run_safeguard(std::stod(argv[2]), std::stoi(argv[3]));
  }
  const std::string svg =
      argc > 1 ? argv[1] : std::string(MAVNAV_SOURCE_DIR) + "/docs/benchmarks/harmonic_scaling.svg";
  std::printf(
      "| map | planner | ok | streamline | length / astar | after shortcut | min clearance m | "
      "mean "
      "clearance m | mean ms | cached re-plan ms | field MB (max) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  {
    const map::LoadedMap loaded =
        map::load_map(std::string(MAVNAV_SOURCE_DIR) + "/data/euroc_power_plant_2015.bt");
    const map::DistanceField field(loaded.grid, map::UnknownPolicy::kOccupied);
    run_map("power plant r=0.5", field, power_plant_queries(field, 0.5, 8), 0.5);
  }
  const std::filesystem::path scen_path =
      std::filesystem::path(MAVNAV_SHARED_DATA_DIR) / "movingai3d/Simple.3dmap.3dscen";
  const std::filesystem::path fallback = "/work/shared/data/movingai3d/Simple.3dmap.3dscen";
  const auto scen_file = std::filesystem::exists(scen_path) ? scen_path : fallback;
  if (std::filesystem::exists(scen_file)) {
    const plan::ScenarioFile file = plan::load_movingai_scenarios(scen_file);
    const map::LoadedMap loaded = map::load_map(file.map_path);
    const map::DistanceField field(loaded.grid, map::UnknownPolicy::kOccupied);
    std::vector<Query> queries;
    const std::size_t half = file.scenarios.size() / 2;
    for (std::size_t k = 0; k < 10; ++k) {
      const auto& s = file.scenarios[k * half / 10];
      queries.push_back({s.start, s.goal});
    }
    run_map("Moving AI Simple r=0", field, queries, 0.0);
  } else {
    std::printf("(Moving AI Simple not found: %s)\n", scen_path.string().c_str());
  }
  std::vector<ScalingPoint> points;
  std::printf("\n| cube n | solved voxels | sweeps | solve ms |\n|---|---|---|---|\n");
  for (const int n : {8, 12, 16, 24, 32, 48}) {
    const map::VoxelGrid grid(Index3(n, n, n), 0.25, Eigen::Vector3d::Zero(),
                              map::VoxelState::kFree);
    const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
    plan::HarmonicSettings settings;
    settings.min_margin_voxels = 1'000'000;
    plan::HarmonicPlanner planner(field, settings);
    plan::PlanRequest q;
    q.start = grid.centre(Index3(1, 1, 1));
    q.goal = grid.centre(Index3(n - 2, n - 2, n - 2));
    q.radius_m = 0.0;
    q.budget.time_ms = 120'000.0;
    const plan::PlanResult r = planner.plan(q);
    const auto& report = planner.last_report();
    std::printf("| %d | %ld | %ld | %.1f | %s\n", n, static_cast<long>(report.solved_voxels),
                static_cast<long>(report.sweeps), report.solve_ms, plan::to_string(r.status));
    points.push_back({report.solved_voxels, report.sweeps, report.solve_ms});
  }
  write_svg(svg, points);
  std::printf("\nwrote %s\n", svg.c_str());
  return 0;
}
