// `mavnav bench suite` and `mavnav bench merge`: outputs, sharding through files, exit codes.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "suite/suite_json.hpp"
#include "test_support.hpp"

namespace mavnav {
namespace {

using nlohmann::json;

std::filesystem::path write_suite(const std::string& name, const std::string& text) {
  const auto file = test::temp_path(name);
  std::ofstream(file) << text;
  return file;
}

const char* kSuite = R"(
suite: cli-small
radius: 0.5
planners: [astar, theta]
maps:
  - name: forest
    generate: {kind: forest, seed: 7, resolution: 0.5}
    queries:
      - pairs: [[5, 5, 3, 40, 42, 4]]
      - random: {count: 4, seed: 9, min_distance_m: 15}
)";

std::string read(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(BenchSuiteCli, PrintsTheTableAndWritesJsonCsvSvg) {
  const auto suite = write_suite("suite.yaml", kSuite);
  const auto csv = test::temp_path("suite.csv");
  const auto svg = test::temp_path("suite.svg");
  const auto out = test::temp_path("suite.json");
  const auto r = test::run_cli("bench suite " + suite.string() + " -j 2 --csv " + csv.string() +
                               " --svg " + svg.string() + " --json-out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("| map | planner | queries | success | median ms | p90 ms |"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("| forest | astar | 5 |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| forest | theta | 5 |"), std::string::npos) << r.out;
  const json j = json::parse(read(out));
  ASSERT_EQ(j["rows"].size(), 2U);
  for (const char* key : {"map", "planner", "queries", "success_rate", "median_ms", "p90_ms",
                          "median_length_ratio", "min_clearance_m"}) {
    EXPECT_TRUE(j["rows"][0].contains(key)) << key;
  }
  ASSERT_EQ(j["queries"].size(), 10U);
  int verified = 0;
  for (const auto& q : j["queries"]) verified += q["verified"].get<bool>() ? 1 : 0;
  const std::string csv_text = read(csv);
  EXPECT_EQ(std::count(csv_text.begin(), csv_text.end(), '\n'), 11);
  const std::string svg_text = read(svg);
  std::size_t circles = 0;
  for (std::size_t i = 0; (i = svg_text.find("<circle", i)) != std::string::npos; ++i) ++circles;
  EXPECT_EQ(circles, static_cast<std::size_t>(verified));
  EXPECT_NE(svg_text.find("</svg>"), std::string::npos);
  for (const auto& f : {suite, csv, svg, out}) std::filesystem::remove(f);
}

TEST(BenchSuiteCli, MergedShardsEqualTheWholeRun) {
  const auto suite = write_suite("shard-suite.yaml", kSuite);
  const auto whole = test::run_cli("bench suite " + suite.string() + " --json -j 1");
  ASSERT_EQ(whole.exit_code, 0) << whole.out;
  const auto a = test::temp_path("shard-a.json");
  const auto b = test::temp_path("shard-b.json");
  ASSERT_EQ(test::run_cli("bench suite " + suite.string() + " --shard 1/2 --json-out " + a.string())
                .exit_code,
            0);
  ASSERT_EQ(
      test::run_cli("bench suite " + suite.string() + " --shard 2/2 -j 2 --json-out " + b.string())
          .exit_code,
      0);
  const auto merged = test::run_cli("bench merge " + b.string() + " " + a.string() + " --json");
  ASSERT_EQ(merged.exit_code, 0) << merged.out;
  EXPECT_EQ(test::suite_json_without_times(json::parse(merged.out)),
            test::suite_json_without_times(json::parse(whole.out)));
  const auto table = test::run_cli("bench merge " + a.string() + " " + b.string());
  EXPECT_NE(table.out.find("| forest | theta | 5 |"), std::string::npos) << table.out;
  for (const auto& f : {suite, a, b}) std::filesystem::remove(f);
}

TEST(BenchSuiteCli, BadInputExitsWithTwoAndNamesTheProblem) {
  struct BadSuite {
    const char* file;
    const char* yaml;
    const char* named;  // what the message must name
  };
  const std::vector<BadSuite> bad_suites = {
      {"bad-planner.yaml",
       "planners: [astar, hyperdrive]\nmaps:\n  - name: m\n    generate: {kind: forest}\n"
       "    queries:\n      - pairs: [[1, 2, 3, 4, 5, 6]]\n",
       "unknown planner 'hyperdrive'"},
      {"bad-map.yaml",
       "planners: [astar]\nmaps:\n  - name: m\n    file: not-here.bt\n    queries:\n"
       "      - pairs: [[1, 2, 3, 4, 5, 6]]\n",
       "not-here.bt"},
      {"bad-number.yaml",
       "planners: [astar]\nmaps:\n  - name: m\n    generate: {kind: forest}\n    radius: 0.5m\n"
       "    queries:\n      - pairs: [[1, 2, 3, 4, 5, 6]]\n",
       "'0.5m'"},
  };
  test::CommandResult r;
  for (const BadSuite& bad : bad_suites) {
    const auto file = write_suite(bad.file, bad.yaml);
    r = test::run_cli("bench suite " + file.string(), true);
    EXPECT_EQ(r.exit_code, 2) << bad.file;
    EXPECT_NE(r.out.find(bad.named), std::string::npos) << r.out;
    std::filesystem::remove(file);
  }

  const auto good = write_suite("good.yaml", kSuite);
  for (const char* shard : {"3/2", "0/2", "1-2", "1/2x"}) {
    r = test::run_cli("bench suite " + good.string() + " --shard " + shard, true);
    EXPECT_EQ(r.exit_code, 2) << shard;
    EXPECT_NE(r.out.find("--shard"), std::string::npos) << r.out;
  }
  r = test::run_cli("bench merge " + good.string(), true);  // YAML, not a JSON result
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("not a `mavnav bench suite --json` result"), std::string::npos) << r.out;
  r = test::run_cli("bench suite /no/such/suite.yaml", true);
  EXPECT_EQ(r.exit_code, 2);
  std::filesystem::remove(good);
}

}  // namespace
}  // namespace mavnav
