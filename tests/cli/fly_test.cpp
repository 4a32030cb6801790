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

TEST(Fly, BadArgumentsExitTwo) {
  EXPECT_EQ(test::run_cli("fly --task t9.9").exit_code, 2);
  EXPECT_EQ(test::run_cli("fly --task t4.1 --pipeline magic").exit_code, 2);
  EXPECT_EQ(test::run_cli("fly --task t4.3 --map /nonexistent.bt").exit_code, 2);
}

}  // namespace
}  // namespace mavnav
