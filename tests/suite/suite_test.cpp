// The suite runner: parsing and its errors, random query drawing, the verifier, determinism across
// threads and shards, aggregation against hand-worked numbers, and the renderings.
#include <gtest/gtest.h>

#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "mavnav/core/error.hpp"
#include "mavnav/suite/suite.hpp"
#include "suite/suite_json.hpp"
#include "test_support.hpp"

namespace mavnav::suite {
namespace {

using Vec = Eigen::Vector3d;

// A small generated forest (0.5 m voxels: 100 × 100 × 40) so the tests stay fast under sanitizers.
const char* kSmallSuite = R"(
suite: small
radius: 0.5
planners:
  - astar
  - theta
  - {planner: astar, simplify: shortcut}
maps:
  - name: forest
    generate: {kind: forest, seed: 7, resolution: 0.5}
    queries:
      - pairs: [[5, 5, 3, 40, 42, 4], [10, 40, 2, 42, 8, 6]]
      - random: {count: 6, seed: 3, min_distance_m: 15}
)";

std::string error_of(const std::string& yaml, const std::filesystem::path& base = ".") {
  try {
    (void)parse_suite(yaml, base, "test.yaml");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kBadInput);
    return e.what();
  }
  return "no error";
}

std::string with_planners(const std::string& planners) {
  return "suite: s\nplanners:\n" + planners +
         "\nmaps:\n  - name: m\n    generate: {kind: forest}\n    queries:\n"
         "      - pairs: [[1, 2, 3, 4, 5, 6]]\n";
}

std::string with_map(const std::string& map_lines) {
  return "suite: s\nplanners: [astar]\nmaps:\n  - name: m\n" + map_lines;
}

TEST(SuiteFile, ParsesPlannersMapsAndQuerySets) {
  const Suite s = parse_suite(kSmallSuite, ".", "small.yaml");
  EXPECT_EQ(s.name, "small");
  ASSERT_EQ(s.planners.size(), 3U);
  EXPECT_EQ(s.planners[2].label, "astar+shortcut");
  EXPECT_EQ(s.planners[2].simplify, path::Simplification::kShortcut);
  ASSERT_EQ(s.maps.size(), 1U);
  const MapSpec& m = s.maps[0];
  ASSERT_TRUE(m.generate.has_value());
  EXPECT_EQ(m.generate->kind, map::MapKind::kForest);
  EXPECT_EQ(m.generate->seed, 7U);
  EXPECT_DOUBLE_EQ(m.generate->resolution, 0.5);
  ASSERT_EQ(m.queries.size(), 2U);
  EXPECT_EQ(m.queries[1].goal, Vec(42, 8, 6));
  ASSERT_EQ(m.random.size(), 1U);
  EXPECT_EQ(m.random[0].count, 6);
  EXPECT_DOUBLE_EQ(m.random[0].min_distance_m, 15.0);
}

TEST(SuiteFile, TaskLegsStartAtTheTakeOffHeight) {
  const Suite s = parse_suite(with_map("    generate: {kind: powerplant}\n    queries:\n"
                                       "      - task: t4.3\n"),
                              ".", "t.yaml");
  // T4.3 (EuRoC 2015): from (0, 0, 0.18) on the ground, climbing 1 m, then four waypoints.
  const auto& q = s.maps[0].queries;
  ASSERT_EQ(q.size(), 4U);
  EXPECT_TRUE(q[0].start.isApprox(Vec(0, 0, 1.18)));
  EXPECT_EQ(q[0].goal, Vec(2, -27, 15));
  EXPECT_EQ(q[1].start, Vec(2, -27, 15));
  EXPECT_EQ(q[3].goal, Vec(0, 0, 1));
}

TEST(SuiteFile, UnknownPlannerIsNamedWithTheAvailableOnes) {
  const std::string e = error_of(with_planners("  - astar\n  - warp-drive"));
  EXPECT_NE(e.find("planners[1]"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown planner 'warp-drive'"), std::string::npos) << e;
  EXPECT_NE(e.find("astar"), std::string::npos) << e;
}

TEST(SuiteFile, OptionalPlannerAbsentFromTheBuildIsLeftOutWithANote) {
  const Suite s =
      parse_suite(with_planners("  - astar\n  - {planner: warp-drive, optional: true}"), ".", "x");
  ASSERT_EQ(s.planners.size(), 1U);
  ASSERT_EQ(s.notes.size(), 1U);
  EXPECT_NE(s.notes[0].find("warp-drive"), std::string::npos);
}

TEST(SuiteFile, ParameterThePlannerDoesNotTakeIsAnError) {
  const std::string e = error_of(with_planners("  - {planner: astar, params: {range: 2}}"));
  EXPECT_NE(e.find("range"), std::string::npos) << e;
}

TEST(SuiteFile, MissingMapIsAnErrorUnlessOptional) {
  const std::string e =
      error_of(with_map("    file: no/such/map.bt\n    queries:\n"
                        "      - pairs: [[1, 2, 3, 4, 5, 6]]\n"));
  EXPECT_NE(e.find("file not found"), std::string::npos) << e;
  EXPECT_NE(e.find("no/such/map.bt"), std::string::npos) << e;
  const Suite s = parse_suite(with_map("    file: no/such/map.bt\n    optional: true\n"
                                       "    queries:\n      - pairs: [[1, 2, 3, 4, 5, 6]]\n"),
                              ".", "x");
  EXPECT_FALSE(s.maps[0].available);
  ASSERT_EQ(s.notes.size(), 1U);
  EXPECT_NE(s.notes[0].find("skipped"), std::string::npos);
}

TEST(SuiteFile, BadNumbersAndKeysAreNamed) {
  const std::string queries = "    queries:\n      - pairs: [[1, 2, 3, 4, 5, 6]]\n";
  const std::string gen = "    generate: {kind: forest}\n";
  struct Case {
    std::string yaml;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {with_map(gen + "    radius: abc\n" + queries),
       "radius: expected a finite number, got 'abc'"},
      {with_map(gen + "    radius: -1\n" + queries), "must be >= 0"},
      {with_map(gen + "    radius: .nan\n" + queries), "expected a finite number"},
      {with_map(gen + "    queries:\n      - random: {count: 0}\n"), "count: must lie in [1"},
      {with_map(gen + "    queries:\n      - random: {count: 2.5}\n"), "expected an integer"},
      {with_map(gen + "    queries:\n      - pairs: [[1, 2, 3, 4, 5]]\n"), "list of 6 numbers"},
      {with_map(gen + "    radus: 1\n" + queries), "unknown key 'radus'"},
      {with_map(gen + "    unknown: maybe\n" + queries), "expected occupied or free"},
      {with_map("    generate: {kind: moon}\n" + queries), "unknown map kind 'moon'"},
      {with_map(gen + "    queries:\n      - teleport: 3\n"), "unknown query set 'teleport'"},
      {with_planners("  - {planner: astar, time_ms: 0}"), "time_ms: must be > 0"},
      {"suite: [unclosed", "not valid YAML"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(c.yaml);
    EXPECT_NE(e.find(c.expected), std::string::npos) << "got: " << e << "\nfor:\n" << c.yaml;
    EXPECT_NE(e.find("test.yaml"), std::string::npos) << e;
  }
}

// Two rooms split by a wall at x ∈ [4, 5): everything left of it is one component, right another.
map::VoxelGrid two_rooms() {
  map::VoxelGrid grid(map::Index3(12, 6, 5), 1.0, Vec::Zero(), map::VoxelState::kFree);
  for (int z = 0; z < 5; ++z) {
    for (int y = 0; y < 6; ++y) grid.set_state(map::Index3(4, y, z), map::VoxelState::kOccupied);
  }
  return grid;
}

// Independent 6-connected flood fill over voxels whose centre clearance is >= r and > 0.
std::vector<int> flood_components(const map::DistanceField& field, double r) {
  const map::VoxelGrid& g = field.grid();
  std::vector<int> label(static_cast<std::size_t>(g.voxel_count()), 0);
  int next = 0;
  for (std::int64_t seed = 0; seed < g.voxel_count(); ++seed) {
    const float e = field.centre_clearance(seed);
    if (label[seed] != 0 || !(e > 0.0F && e >= r)) continue;
    ++next;
    std::deque<std::int64_t> open{seed};
    label[seed] = next;
    while (!open.empty()) {
      const map::Index3 v = g.index_from_linear(open.front());
      open.pop_front();
      for (int axis = 0; axis < 3; ++axis) {
        for (int step : {-1, 1}) {
          map::Index3 w = v;
          w[axis] += step;
          if (!g.contains(w)) continue;
          const std::int64_t i = g.linear_index(w);
          const float ew = field.centre_clearance(i);
          if (label[i] != 0 || !(ew > 0.0F && ew >= r)) continue;
          label[i] = next;
          open.push_back(i);
        }
      }
    }
  }
  return label;
}

TEST(RandomQueries, AreDeterministicConnectedTraversableAndFarEnoughApart) {
  const map::VoxelGrid grid = test::random_grid(map::Index3(30, 24, 10), 0.12, 0.02, 99, 0.5);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  const double r = 0.3;  // at 0.5 m voxels: no blocked face neighbour
  const std::vector<int> label = flood_components(field, r);
  const auto a = draw_connected_pairs(field, r, 40, 5, 3.0);
  const auto b = draw_connected_pairs(field, r, 40, 5, 3.0);
  const auto c = draw_connected_pairs(field, r, 40, 6, 3.0);
  ASSERT_EQ(a.size(), 40U);
  bool differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].start, b[i].start);
    EXPECT_EQ(a[i].goal, b[i].goal);
    differs = differs || a[i].start != c[i].start || a[i].goal != c[i].goal;
    const std::int64_t s = grid.linear_index(grid.index_of(a[i].start));
    const std::int64_t g = grid.linear_index(grid.index_of(a[i].goal));
    EXPECT_TRUE(grid.centre(grid.index_of(a[i].start)).isApprox(a[i].start));
    EXPECT_GE(field.centre_clearance(s), r);
    EXPECT_GE(field.centre_clearance(g), r);
    ASSERT_NE(label[s], 0);
    EXPECT_EQ(label[s], label[g]) << "pair " << i << " spans two components";
    EXPECT_GE((a[i].goal - a[i].start).norm(), 3.0);
  }
  EXPECT_TRUE(differs) << "another seed should give other pairs";
}

TEST(RandomQueries, NeverPairAcrossAWall) {
  const map::VoxelGrid grid = two_rooms();
  const map::DistanceField field(grid, map::UnknownPolicy::kFree);
  const auto pairs = draw_connected_pairs(field, 0.0, 50, 1, 0.0);
  int left = 0;
  for (const Query& q : pairs) {
    EXPECT_EQ(q.start.x() < 4.0, q.goal.x() < 4.0)
        << q.start.transpose() << " → " << q.goal.transpose();
    left += q.start.x() < 4.0 ? 1 : 0;
  }
  EXPECT_GT(left, 0);
  EXPECT_LT(left, 50);
  // No two voxel centres of the 12 × 6 × 5 m box are 20 m apart: a clear error, not an endless
  // loop.
  EXPECT_THROW((void)draw_connected_pairs(field, 0.0, 1, 1, 20.0), Error);
}

// An `ok` answer with the given waypoints and claimed length.
plan::PlanResult ok_answer(std::vector<Eigen::Vector3d> waypoints, double length_m) {
  plan::PlanResult answer;
  answer.status = plan::PlanStatus::kOk;
  answer.waypoints = std::move(waypoints);
  answer.length_m = length_m;
  return answer;
}

TEST(Verifier, RejectsABrokenPathAndAcceptsAGoodOne) {
  const map::VoxelGrid grid = two_rooms();
  const map::DistanceField field(grid, map::UnknownPolicy::kFree);
  const Query q{Vec(1.5, 1.5, 1.5), Vec(1.5, 4.5, 3.5), "hand"};
  const plan::PlanResult good = ok_answer({q.start, Vec(1.5, 4.5, 1.5), q.goal}, 3.0 + 2.0);
  EXPECT_EQ(check_answer(good, q, field, 0.5), "");
  EXPECT_NE(check_answer(ok_answer(good.waypoints, 4.0), q, field, 0.5), "") << "wrong length";
  EXPECT_NE(check_answer(ok_answer({q.start, Vec(1.5, 4.5, 1.5), Vec(1.5, 4.5, 2.5)}, 4.0), q,
                         field, 0.5),
            "")
      << "short of the goal";

  // Through the wall into the other room.
  const Query across{Vec(1.5, 1.5, 1.5), Vec(8.5, 1.5, 1.5), "hand"};
  EXPECT_NE(check_answer(ok_answer({across.start, across.goal}, 7.0), across, field, 0.0), "");
  // Too close to the wall for r = 1 (the segment passes 0.5 m from it).
  const Query near{Vec(3.5, 1.5, 1.5), Vec(3.5, 4.5, 1.5), "hand"};
  const plan::PlanResult grazing = ok_answer({near.start, near.goal}, 3.0);
  EXPECT_EQ(check_answer(grazing, near, field, 0.5), "");
  EXPECT_NE(check_answer(grazing, near, field, 1.0), "");
}

// A planner that always answers with the straight segment: the runner must catch the lie.
class StraightLiar : public plan::Planner {
 public:
  [[nodiscard]] std::string name() const override { return "liar"; }
  plan::PlanResult plan(const plan::PlanRequest& request) override {
    plan::PlanResult r;
    r.status = plan::PlanStatus::kOk;
    r.waypoints = {request.start, request.goal};
    r.length_m = (request.goal - request.start).norm();
    return r;
  }
};

TEST(Runner, MarksPathsThatFailTheVerifierAsRejected) {
  Suite s = parse_suite(with_map("    generate: {kind: forest}\n    queries:\n"
                                 "      - pairs: [[1, 2, 3, 4, 5, 6]]\n"),
                        ".", "x");
  // Replace the map by the two rooms through a pair query across the wall, and inject the liar.
  s.maps[0].generate.reset();
  s.maps[0].file = test::temp_path("two_rooms.bt");
  map::write_octomap_binary(two_rooms(), s.maps[0].file);
  s.maps[0].radius_m = 0.0;
  s.maps[0].queries = {{Vec(1.5, 1.5, 1.5), Vec(8.5, 1.5, 1.5), "across"},
                       {Vec(1.5, 1.5, 1.5), Vec(1.5, 4.5, 3.5), "same room"}};
  RunOptions options;
  options.factory = [](const std::string&, const map::DistanceField&, const plan::PlannerParams&) {
    return std::make_unique<StraightLiar>();
  };
  const SuiteResult r = run_suite(s, options);
  ASSERT_EQ(r.queries.size(), 2U);
  EXPECT_EQ(r.queries[0].status, "ok");
  EXPECT_FALSE(r.queries[0].verified);
  EXPECT_FALSE(r.queries[0].violation.empty());
  EXPECT_TRUE(r.queries[1].verified) << r.queries[1].violation;
  ASSERT_EQ(r.rows.size(), 1U);
  EXPECT_EQ(r.rows[0].violations, 1);
  EXPECT_EQ(r.rows[0].succeeded, 1);
  EXPECT_DOUBLE_EQ(r.rows[0].success_rate, 0.5);
  std::filesystem::remove(s.maps[0].file);
}

class Thrower : public plan::Planner {
 public:
  [[nodiscard]] std::string name() const override { return "thrower"; }
  plan::PlanResult plan(const plan::PlanRequest&) override {
    throw std::runtime_error("out of cheese");
  }
};

TEST(Runner, APlannerThatThrowsFailsItsQueriesNotTheSuite) {
  const Suite s = parse_suite(with_map("    generate: {kind: forest, resolution: 1.0}\n"
                                       "    queries:\n      - pairs: [[1, 2, 3, 4, 5, 6]]\n"),
                              ".", "x");
  RunOptions options;
  options.factory = [](const std::string&, const map::DistanceField&, const plan::PlannerParams&) {
    return std::make_unique<Thrower>();
  };
  const SuiteResult r = run_suite(s, options);
  ASSERT_EQ(r.queries.size(), 1U);
  EXPECT_EQ(r.queries[0].status, "error");
  EXPECT_NE(r.queries[0].reason.find("out of cheese"), std::string::npos);
  EXPECT_EQ(r.rows.at(0).succeeded, 0);
}

// Everything but the measured times.
nlohmann::json without_times(const std::string& json_text) {
  return test::suite_json_without_times(nlohmann::json::parse(json_text));
}

TEST(Runner, ResultsDoNotDependOnThreadsOrShards) {
  const bool sanitized = std::getenv("MAVNAV_SANITIZED") != nullptr;
  if (sanitized) std::cout << "sanitized build: 2 threads instead of 4\n";
  const Suite s = parse_suite(kSmallSuite, ".", "small.yaml");
  RunOptions one;
  one.threads = 1;
  const SuiteResult serial = run_suite(s, one);
  ASSERT_EQ(serial.total_jobs, 8 * 3);
  ASSERT_EQ(serial.queries.size(), 24U);
  int verified = 0;
  for (const QueryResult& q : serial.queries) verified += q.verified ? 1 : 0;
  EXPECT_GE(verified, 18) << "most of these queries have a path";
  RunOptions four;
  four.threads = sanitized ? 2 : 4;
  const SuiteResult parallel = run_suite(s, four);
  EXPECT_EQ(without_times(to_json(serial)), without_times(to_json(parallel)));

  RunOptions first_half = four;
  first_half.shard_count = 2;
  first_half.shard_index = 1;
  RunOptions second_half = first_half;
  second_half.shard_index = 2;
  const SuiteResult a = run_suite(s, first_half);
  const SuiteResult b = run_suite(s, second_half);
  EXPECT_EQ(a.queries.size(), 12U);
  EXPECT_EQ(b.queries.size(), 12U);
  // Through JSON, as `bench merge` sees them, in either order.
  const SuiteResult merged = merge_results(
      {results_from_json(to_json(b), "b.json"), results_from_json(to_json(a), "a.json")});
  EXPECT_EQ(without_times(to_json(serial)), without_times(to_json(merged)));
  EXPECT_EQ(merged.shard, "merged");

  // A part of another run is refused.
  SuiteResult other = a;
  other.total_jobs += 1;
  EXPECT_THROW((void)merge_results({a, other}), Error);
  SuiteResult tampered = a;
  tampered.queries[0].length_m += 1.0;
  EXPECT_THROW((void)merge_results({a, tampered}), Error);
}

// The default route's entry: astar and theta answer, both refined, the shorter reported — never
// longer than either search alone refined (nor than theta's raw path), query by query.
TEST(Runner, AlsoRefineReportsTheShorterRefinedPath) {
  const std::string yaml = R"(
suite: refine
radius: 0.5
planners:
  - theta
  - {planner: astar, simplify: taut}
  - {planner: theta, simplify: taut}
  - {planner: astar, also_refine: [theta], simplify: taut}
maps:
  - name: forest
    generate: {kind: forest, seed: 7, resolution: 0.5}
    queries:
      - random: {count: 6, seed: 3, min_distance_m: 15}
)";
  const Suite s = parse_suite(yaml, ".", "refine.yaml");
  ASSERT_EQ(s.planners.size(), 4U);
  EXPECT_EQ(s.planners[3].label, "astar|theta+taut");
  EXPECT_EQ(s.planners[3].also_refine, std::vector<std::string>{"theta"});
  const SuiteResult r = run_suite(s);
  int compared = 0;
  for (int q = 0; q < 6; ++q) {
    std::map<std::string, const QueryResult*> by;
    for (const QueryResult& x : r.queries) {
      if (x.query_index == q && x.verified) by[x.planner] = &x;
    }
    if (by.count("astar|theta+taut") == 0) continue;
    const double both = by["astar|theta+taut"]->length_m;
    for (const char* other : {"theta", "astar+taut", "theta+taut"}) {
      if (by.count(other) != 0) {
        EXPECT_LE(both, by[other]->length_m + 1e-9) << other << ", query " << q;
        ++compared;
      }
    }
  }
  EXPECT_GE(compared, 12);
  EXPECT_NE(error_of(with_planners("  - {planner: astar, also_refine: [warp-drive]}"))
                .find("also_refine: unknown planner 'warp-drive'"),
            std::string::npos);
}

TEST(Runner, RepetitionsAgreeForDeterministicPlannersAndFiltersApply) {
  Suite s = parse_suite(kSmallSuite, ".", "small.yaml");
  s.repetitions = 3;
  RunOptions options;
  options.planners = {"theta"};
  options.max_queries = 3;
  const SuiteResult r = run_suite(s, options);
  ASSERT_EQ(r.queries.size(), 3U);
  for (const QueryResult& q : r.queries) {
    EXPECT_EQ(q.planner, "theta");
    EXPECT_TRUE(q.repeatable);
  }
  options.planners = {"nope"};
  EXPECT_THROW((void)run_suite(s, options), Error);
}

TEST(Runner, OptionalMissingMapIsSkippedWithANote) {
  const Suite s = parse_suite(with_map("    file: missing.bt\n    optional: true\n"
                                       "    queries:\n      - pairs: [[1, 2, 3, 4, 5, 6]]\n"),
                              ".", "x");
  const SuiteResult r = run_suite(s);
  EXPECT_TRUE(r.queries.empty());
  ASSERT_EQ(r.notes.size(), 1U);
  EXPECT_NE(to_markdown(r).find("skipped"), std::string::npos);
}

QueryResult hand_result(int query, int planner, bool verified, double length, double ms,
                        double clearance) {
  static const std::string kMap = "m";
  static const std::string kPlanners[] = {"a", "b"};
  static const std::string kOk = "ok";
  static const std::string kNoPath = "no_path";
  QueryResult q;
  q.map = kMap;
  q.query_index = query;
  q.planner_index = planner;
  q.planner = kPlanners[planner];
  q.job = query * 2 + planner;
  q.status = verified ? kOk : kNoPath;
  q.verified = verified;
  q.length_m = length;
  q.time_ms = ms;
  q.min_clearance_m = clearance;
  return q;
}

TEST(Aggregate, MatchesHandWorkedNumbers) {
  SuiteResult r;
  r.maps = {"m"};
  r.planners = {"a", "b"};
  // Query 0: a 10 m, b 8 m. Query 1: a 6 m, b fails. Query 2: a 4 m, b 5 m.
  r.queries = {hand_result(0, 0, true, 10, 1, 0.7), hand_result(0, 1, true, 8, 100, 0.6),
               hand_result(1, 0, true, 6, 3, 0.9),  hand_result(1, 1, false, 0, 1000, 0),
               hand_result(2, 0, true, 4, 2, 0.8),  hand_result(2, 1, true, 5, 10, 0.5)};
  aggregate(r);
  EXPECT_DOUBLE_EQ(r.queries[0].length_ratio, 10.0 / 8.0);
  EXPECT_DOUBLE_EQ(r.queries[1].length_ratio, 1.0);
  EXPECT_DOUBLE_EQ(r.queries[2].length_ratio, 1.0);
  EXPECT_TRUE(std::isnan(r.queries[3].length_ratio));
  EXPECT_DOUBLE_EQ(r.queries[5].length_ratio, 5.0 / 4.0);
  ASSERT_EQ(r.rows.size(), 2U);
  const SummaryRow& a = r.rows[0];
  EXPECT_EQ(a.queries, 3);
  EXPECT_DOUBLE_EQ(a.success_rate, 1.0);
  EXPECT_DOUBLE_EQ(a.median_ms, 2.0);
  EXPECT_DOUBLE_EQ(a.p90_ms, 3.0);               // nearest rank: ceil(0.9 · 3) = 3rd of {1, 2, 3}
  EXPECT_DOUBLE_EQ(a.median_length_ratio, 1.0);  // {1, 1, 1.25}
  EXPECT_DOUBLE_EQ(a.min_clearance_m, 0.7);
  const SummaryRow& b = r.rows[1];
  EXPECT_EQ(b.succeeded, 2);
  EXPECT_DOUBLE_EQ(b.success_rate, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(b.median_ms, 100.0);
  EXPECT_DOUBLE_EQ(b.p90_ms, 1000.0);
  EXPECT_DOUBLE_EQ(b.median_length_ratio, 0.5 * (1.0 + 1.25));  // even count: mean of the two
  EXPECT_DOUBLE_EQ(b.min_clearance_m, 0.5);
  const std::string md = to_markdown(r);
  EXPECT_NE(md.find("| m | b | 3 | 67 % | 100 | 1000 | 1.125 | 0.50 | 0 |"), std::string::npos)
      << md;
}

// A minimal well-formedness check: tags nest and close, quotes pair up, '&' starts an entity.
bool well_formed_xml(const std::string& text, std::string& problem) {
  const auto fail = [&](const char* what, const std::string& detail) {
    problem = what;
    problem += detail;
    return false;
  };
  for (std::size_t a = text.find('&'); a != std::string::npos; a = text.find('&', a + 1)) {
    bool entity = false;
    for (const char* e : {"&lt;", "&gt;", "&amp;", "&quot;"})
      entity = entity || text.compare(a, std::strlen(e), e) == 0;
    if (!entity) return fail("bare & in the text", "");
  }
  std::vector<std::string> open;
  std::size_t i = 0;
  while ((i = text.find('<', i)) != std::string::npos) {
    if (text.compare(i, 5, "<?xml") == 0) {
      i = text.find("?>", i);
      if (i == std::string::npos) return fail("unterminated declaration", "");
      continue;
    }
    const std::size_t close = text.find('>', i);
    if (close == std::string::npos) return fail("unterminated tag", "");
    std::string tag = text.substr(i + 1, close - i - 1);
    i = close + 1;
    const bool closing = !tag.empty() && tag.front() == '/';
    const bool empty_element = !tag.empty() && tag.back() == '/';
    if (closing) tag.erase(0, 1);
    if (empty_element) tag.pop_back();
    std::size_t n = 0;
    while (n < tag.size() && (std::isalnum(static_cast<unsigned char>(tag[n])) != 0 ||
                              tag[n] == ':' || tag[n] == '-' || tag[n] == '_')) {
      ++n;
    }
    if (n == 0) return fail("tag without a name: ", tag);
    if (std::count(tag.begin(), tag.end(), '"') % 2 != 0 || tag.find('<') != std::string::npos) {
      return fail("bad attributes: ", tag);
    }
    const std::string name = tag.substr(0, n);
    if (closing) {
      if (open.empty() || open.back() != name) return fail("mismatched closing tag: ", name);
      open.pop_back();
    } else if (!empty_element) {
      open.push_back(name);
    }
  }
  if (!open.empty()) return fail("unclosed tag: ", open.back());
  return true;
}

TEST(Renderings, SvgHasOnePointPerVerifiedPathAndCsvOneLinePerJob) {
  SuiteResult r;
  r.suite = "a <b> & c";
  r.maps = {"m"};
  r.planners = {"a", "b"};
  r.queries = {hand_result(0, 0, true, 10, 1, 0.7), hand_result(0, 1, true, 8, 100, 0.6),
               hand_result(1, 0, true, 6, 3, 0.9),  hand_result(1, 1, false, 0, 1000, 0),
               hand_result(2, 0, true, 4, 2, 0.8),  hand_result(2, 1, true, 5, 10, 0.5)};
  aggregate(r);
  const std::string svg = to_svg(r);
  std::string problem;
  EXPECT_TRUE(well_formed_xml(svg, problem)) << problem;
  std::size_t circles = 0;
  for (std::size_t i = 0; (i = svg.find("<circle", i)) != std::string::npos; ++i) ++circles;
  EXPECT_EQ(circles, 5U);
  EXPECT_NE(svg.find("a &lt;b&gt; &amp; c"), std::string::npos);
  const std::string csv = to_csv(r);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);
  // JSON round trip keeps every field.
  const SuiteResult back = results_from_json(to_json(r), "r");
  EXPECT_EQ(to_json(back), to_json(r));
  EXPECT_THROW((void)results_from_json("{\"rows\": 3}", "broken.json"), Error);
}

TEST(BundledSuites, ParseWithoutTheirData) {
  // The bundled suites must parse even where ../shared/data is absent (their maps are optional).
  for (const char* name : {"euroc", "real", "forest", "movingai3d", "synthetic"}) {
    const auto file = test::repo_path(std::string("bench/suites/") + name + ".yaml");
    LoadOptions options;
    options.data_root = test::temp_path("no-data-here");
    const Suite s = load_suite(file, options);
    EXPECT_EQ(s.name, name);
    EXPECT_GE(s.planners.size(), 4U) << name;
  }
}

}  // namespace
}  // namespace mavnav::suite
