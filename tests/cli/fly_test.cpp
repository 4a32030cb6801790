#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace mavnav {
namespace {

// Behaviour, not speed: the missions fly without touching anything and the log has the
// documented columns.
TEST(Fly, T41WithTheMavnavPipelineSettlesWithoutCollision) {
  const auto log = test::temp_path("t41.csv");
  const auto r = test::run_cli("fly --task t4.1 --seed 2 --json --log " + log.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["collided"].get<bool>());
  for (const auto& w : j["waypoints"]) EXPECT_TRUE(w["settled"].get<bool>()) << w.dump();
  // Issue 6: under 5 s per averaged leg (3.5 settling points), and not below the report's
  // pipeline on the same seed.
  EXPECT_EQ(j["points"]["settling"].get<double>(), 3.5) << j["points"].dump();
  const auto c = test::run_cli("fly --task t4.1 --seed 2 --json --pipeline classic");
  ASSERT_EQ(c.exit_code, 0) << c.out;
  EXPECT_GE(j["points"]["total"].get<double>(),
            nlohmann::json::parse(c.out)["points"]["total"].get<double>());
  std::ifstream in(log);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(
      header.rfind("t,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,est_x,est_y,est_z,sp_x,sp_y,sp_z,", 0),
      0U)
      << header;
}

TEST(Fly, T43PlansAroundThePowerPlantWithoutCollision) {
  const auto r = test::run_cli("fly --task t4.3 --seed 1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["collided"].get<bool>());
  EXPECT_GE(j["min_clearance_m"].get<double>(), 0.33);
  for (const auto& w : j["waypoints"]) EXPECT_TRUE(w["planned"].get<bool>()) << w.dump();
}

// A short empty-world mission file for the CLI tests (≈ 20 s simulated).
std::filesystem::path short_mission_file() {
  const auto path = test::temp_path("short-mission.yaml");
  std::ofstream(path) << "name: short\nstart: [0, 0, 1]\nsettle_s: 2\nwaypoints:\n"
                         "  - {position: [4, 2, 3], duration_s: 9}\n"
                         "  - {position: [0, 0, 1.5], duration_s: 9}\n";
  return path;
}

TEST(Fly, OwnMissionFileOnThePowerPlant) {
  const auto file = test::repo_path("examples/missions/power_plant_hop.yaml");
  const auto r = test::run_cli("fly --mission " + file.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["task"], "power-plant-hop");
  EXPECT_FALSE(j["collided"].get<bool>());
  ASSERT_EQ(j["waypoints"].size(), 2u);
  for (const auto& w : j["waypoints"]) {
    EXPECT_TRUE(w["planned"].get<bool>()) << w.dump();
    EXPECT_TRUE(w["settled"].get<bool>()) << w.dump();
    EXPECT_EQ(w["collisions"].get<int>(), 0);
    EXPECT_GT(w["transit_energy_j"].get<double>(), 0.0);
  }
  EXPECT_GT(j["real_time_factor"].get<double>(), 0.0);
}

TEST(Fly, BadMissionFilesExitTwoNamingTheProblem) {
  const auto bad = test::temp_path("bad-mission.yaml");
  std::ofstream(bad) << "start: [0, 0, 1]\nwaypoints:\n  - {position: [1, 2, 3], sped: 1}\n";
  auto r = test::run_cli("fly --mission " + bad.string(), true);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("waypoints[0].sped"), std::string::npos) << r.out;
  r = test::run_cli("fly --mission /nonexistent/m.yaml", true);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("/nonexistent/m.yaml"), std::string::npos) << r.out;
  // A waypoint beyond the power plant's box (x ≤ 35 m).
  const auto outside = test::temp_path("outside-mission.yaml");
  std::ofstream(outside) << "start: [0, 0, 1]\nwaypoints:\n  - {position: [80, 0, 3]}\n";
  const auto map = test::repo_path("data/euroc_power_plant_2015.bt");
  r = test::run_cli("fly " + map.string() + " --mission " + outside.string(), true);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("waypoints[0].position"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("outside the map"), std::string::npos) << r.out;
  EXPECT_EQ(test::run_cli("fly --task t4.1 --mission " + bad.string()).exit_code, 2);
}

TEST(Fly, ClassicWithThePotentialField) {
  const auto r = test::run_cli("fly --mission " + short_mission_file().string() +
                               " --pipeline classic --potential-field --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["pipeline"], "classic");
  EXPECT_TRUE(j["potential_field"].get<bool>());
  EXPECT_EQ(j["potential_field_kind"], "local");  // the bare flag keeps the report's field
  EXPECT_FALSE(j["emergency_stop"].get<bool>());  // classic flies as the report did
  EXPECT_FALSE(j["collided"].get<bool>());
}

TEST(Fly, HarmonicPotentialField) {
  const auto r = test::run_cli("fly --mission " + short_mission_file().string() +
                               " --potential-field harmonic --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["potential_field"].get<bool>());
  EXPECT_EQ(j["potential_field_kind"], "harmonic");
  ASSERT_EQ(j["harmonic_fields"].size(), 2u);  // one per waypoint
  for (const auto& f : j["harmonic_fields"]) EXPECT_TRUE(f["solved"].get<bool>()) << f;
  EXPECT_FALSE(j["collided"].get<bool>());
  const auto none = nlohmann::json::parse(
      test::run_cli("fly --mission " + short_mission_file().string() + " --json").out);
  EXPECT_EQ(none["potential_field_kind"], "none");
  EXPECT_EQ(
      test::run_cli("fly --mission " + short_mission_file().string() + " --potential-field steep")
          .exit_code,
      2);
}

TEST(Fly, CompareIsIdenticalForOneAndTwoThreads) {
  const std::string base = "fly --compare --mission " + short_mission_file().string() +
                           " --pipelines mavnav,classic --seeds 1-2 --json -j ";
  const auto one = test::run_cli(base + "1");
  const auto two = test::run_cli(base + "2");
  ASSERT_EQ(one.exit_code, 0) << one.out;
  ASSERT_EQ(two.exit_code, 0) << two.out;
  auto a = nlohmann::json::parse(one.out);
  auto b = nlohmann::json::parse(two.out);
  ASSERT_EQ(a["flights"].size(), 4u);
  ASSERT_EQ(a["rows"].size(), 2u);
  EXPECT_EQ(a["ratios"][0]["of"], "mavnav/classic");
  // Everything but the wall-clock figures must match exactly.
  for (auto* doc : {&a, &b}) {
    doc->erase("wall_s");
    doc->erase("threads");
    for (auto& f : (*doc)["flights"]) {
      for (const char* k : {"wall_s", "real_time_factor", "planning_time_s"}) f.erase(k);
    }
    for (auto& row : (*doc)["rows"]) {
      for (const char* k : {"real_time_factor", "mean_planning_time_s"}) row.erase(k);
    }
  }
  EXPECT_EQ(a.dump(), b.dump());
  // The Markdown table names both pipelines.
  const auto table = test::run_cli("fly --compare --mission " + short_mission_file().string() +
                                   " --pipelines mavnav,classic --seeds 1");
  ASSERT_EQ(table.exit_code, 0);
  EXPECT_NE(table.out.find("| short | classic |"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("mavnav/classic"), std::string::npos) << table.out;
}

TEST(Fly, BadArgumentsExitTwo) {
  EXPECT_EQ(test::run_cli("fly --task t9.9").exit_code, 2);
  EXPECT_EQ(test::run_cli("fly --task t4.1 --pipeline magic").exit_code, 2);
  EXPECT_EQ(test::run_cli("fly --task t4.3 --map /nonexistent.bt").exit_code, 2);
  EXPECT_EQ(test::run_cli("fly --compare --seeds 3-1").exit_code, 2);
  EXPECT_EQ(test::run_cli("fly --compare --pipelines mavnav,magic --seeds 1").exit_code, 2);
  EXPECT_EQ(test::run_cli("fly --compare --tasks t9.9 --seeds 1").exit_code, 2);
  EXPECT_EQ(test::run_cli("fly --compare --task t4.1").exit_code, 2);
  EXPECT_EQ(test::run_cli("fly --task t4.1 --emergency-stop --no-emergency-stop").exit_code, 2);
  EXPECT_EQ(test::run_cli("fly --task t4.1 --terminal-warp -1").exit_code, 2);
  EXPECT_EQ(test::run_cli("fly --task t4.1 --segment 0").exit_code, 2);
  EXPECT_EQ(test::run_cli("fly --task t4.1 --controller-tilt 85").exit_code, 2);
  EXPECT_EQ(test::run_cli("fly --task t4.1 --straight-brake-thrust 0").exit_code, 2);
  EXPECT_EQ(test::run_cli("fly --task t4.1 --straight-brake-thrust 1.1").exit_code, 2);
  EXPECT_EQ(test::run_cli("fly --task t4.1 --controller-kp 0").exit_code, 2);
  EXPECT_EQ(test::run_cli("fly --task t4.1 --controller-kv-z -1").exit_code, 2);
}

}  // namespace
}  // namespace mavnav
