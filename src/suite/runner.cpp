// Running a suite: the job list, query drawing, worker threads and the verifier.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <sstream>
#include <thread>

#include "mavnav/core/error.hpp"
#include "mavnav/map/map_io.hpp"
#include "mavnav/plan/grid_search.hpp"
#include "mavnav/suite/suite.hpp"

namespace mavnav::suite {
namespace {

constexpr int kGoalAttemptsPerStart = 2000;
constexpr int kStartAttemptsPerPair = 1000;

// The seed a randomised planner gets for one query: a function of the map and query only, so it
// does not change with sharding, thread count or the planner filter.
std::uint64_t query_seed(int map_index, int query_index) {
  SplitMix64 mix((static_cast<std::uint64_t>(map_index) << 32) ^
                 static_cast<std::uint64_t>(query_index));
  return mix.next();
}

double median_of(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

struct LoadedField {
  map::VoxelGrid grid;
  std::unique_ptr<map::DistanceField> field;
};

LoadedField load(const MapSpec& m) {
  LoadedField out;
  if (m.generate) {
    out.grid = map::generate_map(*m.generate);
    if (m.crop) out.grid = out.grid.cropped(*m.crop);
  } else {
    map::LoadOptions options;
    options.crop = m.crop;
    options.memory_limit_bytes = m.memory_limit_bytes;
    out.grid = map::load_map(m.file, options).grid;
  }
  out.field = std::make_unique<map::DistanceField>(out.grid, m.unknown);
  return out;
}

}  // namespace

std::vector<Query> draw_connected_pairs(const map::DistanceField& field, double radius_m, int count,
                                        std::uint64_t seed, double min_distance_m) {
  if (count <= 0) return {};
  plan::GridSearch search(field);
  const plan::Traversability& t = search.traversability(radius_m);
  const map::VoxelGrid& grid = field.grid();
  // Traversable voxels, in index order, so the draw depends on the seed alone.
  std::vector<std::int64_t> candidates;
  for (int z = 0; z < grid.size().z(); ++z) {
    for (int y = 0; y < grid.size().y(); ++y) {
      const std::int64_t row = search.padded_index(map::Index3(0, y, z));
      const std::int64_t linear = grid.linear_index(map::Index3(0, y, z));
      for (int x = 0; x < grid.size().x(); ++x) {
        if (t.traversable[row + x]) candidates.push_back(linear + x);
      }
    }
  }
  std::ostringstream where;
  where << "random queries (seed " << seed << ", radius " << radius_m << " m, min distance "
        << min_distance_m << " m)";
  if (candidates.empty()) {
    throw Error(ErrorKind::kBadInput, where.str() + ": no voxel of the map is traversable");
  }
  SplitMix64 rng(seed);
  const auto pick = [&] { return candidates[rng.next() % candidates.size()]; };
  std::vector<Query> pairs;
  pairs.reserve(static_cast<std::size_t>(count));
  while (static_cast<int>(pairs.size()) < count) {
    bool found = false;
    for (int s = 0; s < kStartAttemptsPerPair && !found; ++s) {
      const map::Index3 start = grid.index_from_linear(pick());
      const std::int32_t component = t.component[search.padded_index(start)];
      for (int g = 0; g < kGoalAttemptsPerStart; ++g) {
        const map::Index3 goal = grid.index_from_linear(pick());
        if (t.component[search.padded_index(goal)] != component) continue;
        if ((grid.centre(goal) - grid.centre(start)).norm() < min_distance_m) continue;
        pairs.push_back({grid.centre(start), grid.centre(goal), "random"});
        found = true;
        break;
      }
    }
    if (!found) {
      throw Error(ErrorKind::kBadInput,
                  where.str() + ": found only " + std::to_string(pairs.size()) + " of " +
                      std::to_string(count) + " connected pairs within the attempt budget");
    }
  }
  return pairs;
}

std::string check_answer(const plan::PlanResult& answer, const Query& query,
                         const map::DistanceField& field, double radius_m, double snap_distance_m) {
  if (answer.waypoints.empty()) return "the path has no waypoints";
  for (const auto& p : answer.waypoints) {
    if (!p.allFinite()) return "a waypoint is not finite";
  }
  std::string problem =
      path::verify(answer.waypoints, query.start, query.goal, field, radius_m, snap_distance_m);
  if (!problem.empty()) return problem;
  const double length = plan::path_length(answer.waypoints);
  if (std::abs(length - answer.length_m) > 1e-6 * std::max(1.0, length)) {
    std::ostringstream s;
    s << "reported length " << answer.length_m << " m differs from the polyline's " << length
      << " m";
    return s.str();
  }
  return {};
}

SuiteResult run_suite(const Suite& suite, const RunOptions& options) {
  if (options.shard_count < 1 || options.shard_index < 1 ||
      options.shard_index > options.shard_count) {
    throw Error(ErrorKind::kBadInput, "shard " + std::to_string(options.shard_index) + "/" +
                                          std::to_string(options.shard_count) +
                                          ": expected K/N with 1 <= K <= N");
  }
  if (options.threads < 0) throw Error(ErrorKind::kBadInput, "threads must be >= 0");
  if (options.max_queries && *options.max_queries < 1) {
    throw Error(ErrorKind::kBadInput, "max queries must be >= 1");
  }
  const int threads = options.threads > 0
                          ? options.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const PlannerFactory factory =
      options.factory ? options.factory
                      : PlannerFactory([](const std::string& name, const map::DistanceField& f,
                                          const plan::PlannerParams& p) {
                          return plan::make_planner(name, f, p);
                        });

  SuiteResult result;
  result.suite = suite.name;
  result.shard = std::to_string(options.shard_index) + "/" + std::to_string(options.shard_count);
  result.notes = suite.notes;
  std::vector<const PlannerSpec*> planners;
  for (const PlannerSpec& p : suite.planners) {
    const bool wanted = options.planners.empty() ||
                        std::find_if(options.planners.begin(), options.planners.end(),
                                     [&](const auto& f) { return f == p.label || f == p.name; }) !=
                            options.planners.end();
    if (wanted) planners.push_back(&p);
  }
  for (const auto& f : options.planners) {
    if (std::none_of(suite.planners.begin(), suite.planners.end(),
                     [&](const PlannerSpec& p) { return f == p.label || f == p.name; })) {
      throw Error(ErrorKind::kBadInput,
                  "planner filter: suite " + suite.name + " has no planner '" + f + "'");
    }
  }
  for (const PlannerSpec* p : planners) result.planners.push_back(p->label);
  const auto planner_count = static_cast<std::int64_t>(planners.size());

  // Job ids: map by map, query by query, planner by planner.
  std::vector<int> query_counts;
  std::vector<std::int64_t> first_job;
  std::int64_t total = 0;
  for (const MapSpec& m : suite.maps) {
    result.maps.push_back(m.name);
    int n = static_cast<int>(m.queries.size());
    for (const RandomDraw& d : m.random) n += d.count;
    if (options.max_queries) n = std::min(n, *options.max_queries);
    query_counts.push_back(n);
    first_job.push_back(total);
    total += n * planner_count;
  }
  result.total_jobs = total;
  const auto in_shard = [&](std::int64_t job) {
    return job % options.shard_count == options.shard_index - 1;
  };
  std::int64_t shard_total = 0;
  for (std::int64_t j = 0; j < total; ++j) shard_total += in_shard(j) ? 1 : 0;

  std::mutex progress_mutex;
  std::int64_t done = 0;
  for (std::size_t mi = 0; mi < suite.maps.size(); ++mi) {
    const MapSpec& m = suite.maps[mi];
    std::vector<std::int64_t> jobs;
    for (std::int64_t j = first_job[mi]; j < first_job[mi] + query_counts[mi] * planner_count;
         ++j) {
      if (in_shard(j)) jobs.push_back(j);
    }
    if (jobs.empty() || !m.available) continue;
    if (options.progress) options.progress({done, shard_total, m.name});
    const LoadedField loaded = load(m);
    const map::DistanceField& field = *loaded.field;
    std::vector<Query> queries = m.queries;
    for (const RandomDraw& d : m.random) {
      if (static_cast<int>(queries.size()) >= query_counts[mi]) break;
      try {
        const auto drawn =
            draw_connected_pairs(field, m.radius_m, d.count, d.seed, d.min_distance_m);
        queries.insert(queries.end(), drawn.begin(), drawn.end());
      } catch (const Error& e) {
        throw Error(e.kind(), "map '" + m.name + "': " + e.what());
      }
    }
    queries.resize(static_cast<std::size_t>(query_counts[mi]));

    const std::size_t base = result.queries.size();
    result.queries.resize(base + jobs.size());
    // One planner at a time, so at most `threads` search workspaces exist on a large map.
    for (std::int64_t pi = 0; pi < planner_count; ++pi) {
      const PlannerSpec& spec = *planners[pi];
      std::vector<std::size_t> slots;
      for (std::size_t s = 0; s < jobs.size(); ++s) {
        if ((jobs[s] - first_job[mi]) % planner_count == pi) slots.push_back(s);
      }
      if (slots.empty()) continue;
      std::atomic<std::size_t> next{0};
      std::exception_ptr failure;
      std::mutex failure_mutex;
      const auto work = [&] {
        try {
          std::unique_ptr<plan::Planner> planner = factory(spec.name, field, spec.params);
          if (!planner) {
            throw Error(ErrorKind::kBadInput, "planner '" + spec.name + "' is not in this build");
          }
          std::vector<std::unique_ptr<plan::Planner>> also;
          for (const std::string& name : spec.also_refine) {
            if (name == spec.name) continue;
            also.push_back(factory(name, field, {}));
            if (!also.back()) {
              throw Error(ErrorKind::kBadInput, "planner '" + name + "' is not in this build");
            }
          }
          std::vector<double> times(static_cast<std::size_t>(suite.repetitions));
          bool warm = false;
          const auto run_repetitions =
              [&](plan::Planner& planner_ref, const plan::PlanRequest& request,
                  plan::PlanResult& first, std::vector<double>& ms, bool& repeatable) {
                for (int r = 0; r < suite.repetitions; ++r) {
                  const auto started = std::chrono::steady_clock::now();
                  const auto refine = [&](plan::PlanResult& answer) {
                    if (answer.status == plan::PlanStatus::kOk &&
                        spec.simplify != path::Simplification::kNone) {
                      answer.waypoints =
                          path::simplify(answer.waypoints, spec.simplify, field, m.radius_m);
                      answer.length_m = plan::path_length(answer.waypoints);
                    }
                  };
                  plan::PlanResult answer = planner_ref.plan(request);
                  refine(answer);
                  // `also_refine`: the shortest refined path of all the searches (as
                  // pipeline::plan_route), each later search with the time the others left.
                  // Only an ok answer is refined further (as pipeline::plan_route), and two
                  // waypoints are the straight segment, already the shortest.
                  const bool refine_more =
                      answer.status == plan::PlanStatus::kOk && answer.waypoints.size() > 2;
                  for (const auto& other : also) {
                    if (!refine_more) break;
                    plan::PlanRequest other_request = request;
                    other_request.budget.time_ms =
                        request.budget.time_ms - std::chrono::duration<double, std::milli>(
                                                     std::chrono::steady_clock::now() - started)
                                                     .count();
                    if (other_request.budget.time_ms <= 0.0) break;
                    plan::PlanResult seed = other->plan(other_request);
                    refine(seed);
                    const std::int64_t expanded = answer.stats.expanded + seed.stats.expanded;
                    if (seed.status == plan::PlanStatus::kOk && seed.length_m < answer.length_m) {
                      answer = std::move(seed);
                    }
                    answer.stats.expanded = expanded;
                  }
                  ms[r] = std::chrono::duration<double, std::milli>(
                              std::chrono::steady_clock::now() - started)
                              .count();
                  if (r == 0) {
                    first = std::move(answer);
                  } else if (answer.status != first.status || answer.waypoints != first.waypoints) {
                    repeatable = false;
                  }
                }
              };
          const auto report_progress = [&] {
            const std::lock_guard lock(progress_mutex);
            ++done;
            if (options.progress) options.progress({done, shard_total, m.name});
          };
          for (std::size_t k = next++; k < slots.size(); k = next++) {
            const std::size_t slot = slots[k];
            const std::int64_t job = jobs[slot];
            const int qi = static_cast<int>((job - first_job[mi]) / planner_count);
            QueryResult& out = result.queries[base + slot];
            out.job = job;
            out.map_index = static_cast<int>(mi);
            out.query_index = qi;
            out.planner_index = static_cast<int>(pi);
            out.map = m.name;
            out.planner = spec.label;
            out.query = queries[qi];
            out.seed = query_seed(static_cast<int>(mi), qi);
            plan::PlanRequest request;
            request.start = out.query.start;
            request.goal = out.query.goal;
            request.radius_m = m.radius_m;
            request.unknown = m.unknown;
            request.budget = spec.budget;
            request.snap_distance_m = m.snap_distance_m;
            request.seed = out.seed;
            if (!warm) {
              // Untimed: per-map preparation (e.g. the grid planners' connected components at this
              // radius) is done once per planner object, not charged to its first query.
              plan::PlanRequest warm_up = request;
              warm_up.goal = warm_up.start;
              warm_up.budget.time_ms = 1.0;
              warm_up.budget.max_expansions = 1;
              try {
                (void)planner->plan(warm_up);
                for (const auto& other : also) (void)other->plan(warm_up);
              } catch (const std::exception&) {
                // The timed query below meets the same problem and records it.
              }
              warm = true;
            }
            plan::PlanResult first;
            try {
              run_repetitions(*planner, request, first, times, out.repeatable);
            } catch (const std::exception& e) {
              // A planner that throws on one query fails that query, not the whole suite.
              out.status = "error";
              out.reason = std::string("the planner threw: ") + e.what();
              out.time_ms = 0.0;
              report_progress();
              continue;
            }

            out.status = plan::to_string(first.status);
            out.reason = first.reason;
            out.time_ms = median_of(times);
            out.expansions = first.stats.expanded;
            if (first.status == plan::PlanStatus::kOk) {
              out.violation = check_answer(first, out.query, field, m.radius_m, m.snap_distance_m);
              out.verified = out.violation.empty();
              const path::PathMetrics metrics = path::measure(first.waypoints, field);
              out.length_m = metrics.length_m;
              // A verified path keeps clearance >= r on every segment (segment_clear), which can be
              // tighter than the field's cell-by-cell lower bound that measure() reports.
              out.min_clearance_m = out.verified ? std::max(metrics.min_clearance_m, m.radius_m)
                                                 : metrics.min_clearance_m;
              out.waypoints = metrics.waypoints;
            }
            report_progress();
          }
        } catch (...) {
          const std::lock_guard lock(failure_mutex);
          if (!failure) failure = std::current_exception();
          next = slots.size();
        }
      };
      const int workers = std::min<int>(threads, static_cast<int>(slots.size()));
      std::vector<std::thread> pool;
      for (int w = 1; w < workers; ++w) pool.emplace_back(work);
      work();
      for (auto& t : pool) t.join();
      if (failure) std::rethrow_exception(failure);
    }
  }
  aggregate(result);
  return result;
}

}  // namespace mavnav::suite
