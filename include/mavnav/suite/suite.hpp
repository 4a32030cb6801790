// Benchmark suites: many planners on many queries over many maps, checked and tabulated.
//
// A suite file (YAML, see docs/suite.md) names maps (files or generated ones), the query sets of
// each (explicit start/goal pairs, Moving AI scenarios, the EuRoC T4.3 legs, waypoint lists, the
// ETH forest pairs, or N random pairs drawn with a seed), the safety radius and unknown-space
// policy per map, the planners with their parameters and budgets, and a repetition count.
// The runner turns the suite into a fixed list of jobs (one per query and planner), runs them on
// worker threads (one planner object per thread and planner, one distance field per map shared
// read-only), writes each result into its own slot and checks every returned path with the
// independent verifier (path::verify at the map's radius). Everything but the measured times is
// a function of the suite alone: the same for any thread count and, after merging, for any
// sharding. Ratios to the best length of a query are computed when aggregating, so merged shards
// compare every planner of a query. The library never prints: progress goes to a callback.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mavnav/map/distance_field.hpp"
#include "mavnav/map/generate.hpp"
#include "mavnav/map/map_io.hpp"
#include "mavnav/path/simplify.hpp"
#include "mavnav/plan/planner.hpp"

namespace mavnav::suite {

struct PlannerSpec {
  std::string name;   // registry name, plan::make_planner
  std::string label;  // name in tables: the name, or name+simplification, or the suite's `label`
  plan::PlannerParams params;
  plan::Budget budget;
  path::Simplification simplify = path::Simplification::kNone;  // applied to the planner's path
  // Further planners on the same query, their paths simplified too; the shortest is the answer
  // (pipeline::plan_route's default route: astar, also_refine theta, taut). Expansions are summed,
  // the time is the whole, and each later search gets the time budget the earlier ones left.
  std::vector<std::string> also_refine;
  bool optional = false;  // absent from this build: left out with a note instead of an error
};

struct Query {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  // world frame, m
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  std::string source;  // where it came from: "pairs", "random", "scen:…", "task:t4.3", …
};

// N start/goal voxel centres drawn from the traversable voxels at a radius (see
// draw_connected_pairs).
struct RandomDraw {
  int count = 0;
  std::uint64_t seed = 1;
  double min_distance_m = 0.0;
};

struct MapSpec {
  std::string name;
  std::filesystem::path file;                    // resolved path; empty when generated
  std::optional<map::GenerateOptions> generate;  // a `mavnav gen` map instead of a file
  std::optional<Eigen::AlignedBox3d> crop;       // world frame
  double radius_m = 0.5;
  map::UnknownPolicy unknown = map::UnknownPolicy::kOccupied;
  double snap_distance_m = 0.0;
  std::int64_t memory_limit_bytes = map::kDefaultMemoryLimitBytes;
  bool optional = false;
  bool available = true;           // false: an optional map whose files are missing
  std::string missing_note;        // why it is unavailable
  std::vector<Query> queries;      // the explicit ones, in file order
  std::vector<RandomDraw> random;  // drawn after loading, appended after `queries`
};

// Deterministic suites (`deterministic: true`, or LoadOptions::deterministic): every planner's
// time budget becomes this backstop, so only counted budgets (max_expansions; the samplers must
// give one) end a search, and a suite's JSON is identical from run to run except its times.
inline constexpr double kDeterministicBackstopMs = 600'000.0;

struct Suite {
  std::string name;
  std::filesystem::path file;
  int repetitions = 1;
  bool deterministic = false;
  std::vector<MapSpec> maps;
  std::vector<PlannerSpec> planners;
  std::vector<std::string> notes;  // optional planners left out, optional maps missing
};

struct LoadOptions {
  // Replaces the suite's `data_root` (relative paths resolve against the working directory).
  std::optional<std::filesystem::path> data_root;
  bool deterministic = false;  // as if the suite said `deterministic: true`
};

// Reads and checks a suite file. Throws mavnav::Error(kBadInput) naming the file, the entry and
// the problem: unknown key, bad number, unknown planner or parameter, missing map or query file.
Suite load_suite(const std::filesystem::path& file, const LoadOptions& options = {});
// The same from text; relative paths resolve against `base_dir`.
Suite parse_suite(const std::string& yaml, const std::filesystem::path& base_dir,
                  const std::string& file_name, const LoadOptions& options = {});

// `count` pairs of voxel centres that are traversable at `radius_m` (the grid planners' rule), lie
// in one connected component and are at least `min_distance_m` apart; a SplitMix64 stream seeded
// with `seed` picks the start among all traversable voxels and the goal among the start's
// component. Throws mavnav::Error(kBadInput) when no such pairs can be found within the attempt
// budget (e.g. no component spans min_distance_m).
std::vector<Query> draw_connected_pairs(const map::DistanceField& field, double radius_m, int count,
                                        std::uint64_t seed, double min_distance_m);

// The verifier's verdict on one planner answer: empty when the path runs from start to goal with
// clearance ≥ radius everywhere but on the snap legs path::verify allows for snap_distance_m, and
// its reported length matches the polyline.
std::string check_answer(const plan::PlanResult& answer, const Query& query,
                         const map::DistanceField& field, double radius_m,
                         double snap_distance_m = 0.0);

struct QueryResult {
  std::int64_t job = 0;  // index in the suite's job list: map, then query, then planner
  int map_index = 0;
  int query_index = 0;
  int planner_index = 0;
  std::string map;
  std::string planner;  // label
  Query query;
  std::string status;     // plan::to_string of the planner's status
  std::string reason;     // the planner's reason when not ok
  bool verified = false;  // ok and accepted by check_answer
  std::string violation;  // check_answer's verdict when ok but rejected
  double length_m = 0.0;  // measured on the returned polyline
  double length_ratio = std::numeric_limits<double>::quiet_NaN();  // to the query's best; aggregate
  double min_clearance_m = 0.0;  // path::measure bound, raised to r when verified
  int waypoints = 0;
  double time_ms = 0.0;  // median wall time of plan() (+ simplification) over the repetitions
  std::int64_t expansions = 0;
  bool repeatable = true;  // every repetition returned the same status and waypoints
  std::uint64_t seed = 0;  // PlanRequest::seed
};

struct SummaryRow {
  std::string map;
  std::string planner;
  int queries = 0;            // attempted
  int succeeded = 0;          // verified paths
  double success_rate = 0.0;  // succeeded / queries
  double median_ms = 0.0;     // over all attempted queries
  double p90_ms = 0.0;        // nearest rank
  double median_length_ratio = std::numeric_limits<double>::quiet_NaN();  // over succeeded
  double min_clearance_m = std::numeric_limits<double>::quiet_NaN();      // over succeeded
  int violations = 0;  // ok answers the verifier rejected
};

struct SuiteResult {
  std::string suite;
  std::int64_t total_jobs = 0;        // in the whole (unsharded) suite
  std::string shard;                  // "K/N", or "merged"
  std::vector<std::string> maps;      // suite order
  std::vector<std::string> planners;  // labels, suite order
  std::vector<std::string> notes;     // skipped maps and planners
  std::vector<QueryResult> queries;   // by job id
  std::vector<SummaryRow> rows;       // by map, then planner; filled by aggregate()
};

struct Progress {
  std::int64_t done = 0;
  std::int64_t total = 0;  // jobs of this shard
  std::string map;         // being run
};

using PlannerFactory = std::function<std::unique_ptr<plan::Planner>(
    const std::string& name, const map::DistanceField& field, const plan::PlannerParams& params)>;

struct RunOptions {
  int threads = 1;                                // 0: all hardware threads
  int shard_index = 1;                            // K of K/N, 1-based
  int shard_count = 1;                            // job i belongs to shard (i mod N) + 1
  std::vector<std::string> planners;              // labels or names to keep; empty: all
  std::optional<int> max_queries;                 // per map, the first N
  std::function<void(const Progress&)> progress;  // called from one thread at a time
  PlannerFactory factory;  // default plan::make_planner (tests inject planners)
};

// Runs this shard of the suite; the result is aggregated. Throws mavnav::Error on a map that
// fails to load or a random draw that cannot be satisfied.
SuiteResult run_suite(const Suite& suite, const RunOptions& options = {});

// Fills length_ratio of every query result and the summary rows.
void aggregate(SuiteResult& result);

// Combines shard results of one suite (same name, jobs and planners); a job present twice must
// agree (times aside). Throws mavnav::Error(kBadInput) otherwise. The result is aggregated.
SuiteResult merge_results(const std::vector<SuiteResult>& parts);

// {"suite", "shard", "total_jobs", "maps", "planners", "notes", "rows":[…], "queries":[…]}.
std::string to_json(const SuiteResult& result);
// Parses to_json's output; `what` names the source in errors.
SuiteResult results_from_json(const std::string& text, const std::string& what);
// Median / p90 time, median length ratio, success rate per map and planner, notes below.
std::string to_markdown(const SuiteResult& result);
// One line per query and planner, with a header.
std::string to_csv(const SuiteResult& result);
// Scatter of log10 time vs length ratio, one colour per planner, one <circle> per verified path
// with a ratio.
std::string to_svg(const SuiteResult& result);

}  // namespace mavnav::suite
