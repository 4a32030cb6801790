// Mission files: the bundled examples parse to what they say, and every kind of bad input is a
// mavnav::Error naming the file and the key.
#include <gtest/gtest.h>

#include <fstream>

#include "mavnav/core/error.hpp"
#include "mavnav/map/voxel_grid.hpp"
#include "mavnav/sim/mission.hpp"
#include "test_support.hpp"

namespace mavnav::sim {
namespace {

std::filesystem::path write(const std::string& name, const std::string& text) {
  const auto path = test::temp_path(name);
  std::ofstream(path) << text;
  return path;
}

// The error's kind and message, from loading `text` as a mission file.
std::pair<ErrorKind, std::string> load_error(const std::string& text) {
  const auto path = write("bad.yaml", text);
  try {
    (void)load_mission(path);
  } catch (const Error& e) {
    return {e.kind(), e.what()};
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return {ErrorKind::kBadInput, ""};
}

const std::string kMinimal = "start: [0, 0, 1]\nwaypoints:\n  - position: [1, 2, 3]\n";

TEST(MissionFile, TheT43ExampleIsTheTask) {
  const auto file = test::repo_path("examples/missions/euroc_t4_3.yaml");
  const Mission m = load_mission(file);
  const Mission t43 = make_task("t4.3");
  EXPECT_EQ(m.start_position, t43.start_position);
  EXPECT_EQ(m.start_on_ground, t43.start_on_ground);
  EXPECT_EQ(m.settle_s, t43.settle_s);
  ASSERT_EQ(m.waypoints.size(), t43.waypoints.size());
  for (std::size_t i = 0; i < m.waypoints.size(); ++i) {
    EXPECT_EQ(m.waypoints[i].position, t43.waypoints[i].position);
    EXPECT_EQ(m.waypoints[i].duration_s, t43.waypoints[i].duration_s);
  }
  ASSERT_EQ(m.pose_sensors.size(), 1u);
  // The map resolves against the file's folder to the bundled power plant.
  EXPECT_TRUE(m.map_path.is_absolute());
  EXPECT_TRUE(
      std::filesystem::equivalent(m.map_path, test::repo_path("data/euroc_power_plant_2015.bt")));
}

TEST(MissionFile, EveryKeyIsRead) {
  const auto path = write("full.yaml", R"(name: full
start: [1, 2, 0.18]
start_on_ground: true
settle_s: 4.5
takeoff_height_m: 2
waypoints:
  - {position: [3, 4, 5], duration_s: 7, yaw_rad: 0.5}
  - position: [6, 7, 8]
pose_sensors:
  - {rate_hz: 50, delay_s: 0.02, sigma_position_m: 0.03, sigma_attitude_rad: 0.04}
  - failures:
      - {kind: growing_bias, start_s: 10, end_s: 20, magnitude: 0.1}
      - {kind: dropout, start_s: 30}
wind: {mean_m_s: [1, -1, 0], gust_sigma_m_s: 0.3, gust_time_constant_s: 3}
)");
  const Mission m = load_mission(path);
  EXPECT_EQ(m.name, "full");
  EXPECT_TRUE(m.map_path.empty());
  EXPECT_EQ(m.start_position, Eigen::Vector3d(1, 2, 0.18));
  EXPECT_TRUE(m.start_on_ground);
  EXPECT_EQ(m.settle_s, 4.5);
  EXPECT_EQ(m.takeoff_height_m, 2.0);
  ASSERT_EQ(m.waypoints.size(), 2u);
  EXPECT_EQ(m.waypoints[0].yaw_rad, 0.5);
  EXPECT_EQ(m.waypoints[0].duration_s, 7.0);
  EXPECT_EQ(m.waypoints[1].duration_s, MissionWaypoint{}.duration_s);  // default kept
  ASSERT_EQ(m.pose_sensors.size(), 2u);
  EXPECT_EQ(m.pose_sensors[0].rate_hz, 50.0);
  EXPECT_EQ(m.pose_sensors[0].sigma_attitude_rad, 0.04);
  ASSERT_EQ(m.pose_sensors[1].failures.size(), 2u);
  EXPECT_EQ(m.pose_sensors[1].failures[0].kind, FailureKind::kGrowingBias);
  EXPECT_EQ(m.pose_sensors[1].failures[0].end_s, 20.0);
  EXPECT_EQ(m.pose_sensors[1].failures[1].kind, FailureKind::kDropout);
  EXPECT_TRUE(std::isinf(m.pose_sensors[1].failures[1].end_s));
  EXPECT_EQ(m.wind.mean_m_s, Eigen::Vector3d(1, -1, 0));
  EXPECT_EQ(m.wind.gust_time_constant_s, 3.0);
}

TEST(MissionFile, DefaultsToOneSensorAndTheFileName) {
  const auto path = write("minimal.yaml", kMinimal);
  const Mission m = load_mission(path);
  EXPECT_EQ(m.name, path.stem().string());
  EXPECT_EQ(m.pose_sensors.size(), 1u);
  EXPECT_FALSE(m.start_on_ground);
}

TEST(MissionFile, EachErrorNamesFileAndKey) {
  struct Case {
    std::string text;
    std::string key;  // expected in the message
  };
  const std::vector<Case> cases = {
      {kMinimal + "colour: red\n", "colour"},                                  // unknown key
      {"start: [0, 0, 1]\nwaypoints:\n  - {position: [1, 2, 3], speed: 2}\n",  // unknown, nested
       "waypoints[0].speed"},
      {"start: [0, 0, 1]\nwaypoints:\n  - position: [1, two, 3]\n", "waypoints[0].position[1]"},
      {"start: [0, .nan, 1]\nwaypoints:\n  - position: [1, 2, 3]\n", "start[1]"},  // NaN
      {"start: [0, 0, 1]\nwaypoints:\n  - {position: [1, 2, .inf]}\n", "waypoints[0].position[2]"},
      {"start: [0, 0]\nwaypoints:\n  - position: [1, 2, 3]\n", "start"},  // wrong shape
      {"waypoints:\n  - position: [1, 2, 3]\n", "start"},                 // missing
      {"start: [0, 0, 1]\n", "waypoints"},                                // missing
      {"start: [0, 0, 1]\nwaypoints: []\n", "waypoints"},
      {"start: [0, 0, 1]\nwaypoints:\n  - {position: [1, 2, 3], duration_s: -1}\n",
       "waypoints[0].duration_s"},
      {"start: [0, 0, 1]\nwaypoints:\n  - {position: [1, 2, -3]}\n", "waypoints[0].position"},
      {kMinimal + "start_on_ground: maybe\n", "start_on_ground"},
      {kMinimal + "settle_s: [1]\n", "settle_s"},
      {kMinimal + "pose_sensors:\n  - failures:\n      - {kind: gremlins, start_s: 1}\n",
       "pose_sensors[0].failures[0].kind"},
      {kMinimal + "pose_sensors:\n  - failures:\n      - {kind: frozen}\n",
       "pose_sensors[0].failures[0].start_s"},
      {kMinimal + "wind: {mean_m_s: [1, 0, 0], gust: 2}\n", "wind.gust"},
  };
  for (const auto& c : cases) {
    const auto [kind, message] = load_error(c.text);
    SCOPED_TRACE(c.text);
    EXPECT_EQ(kind, ErrorKind::kBadInput);
    EXPECT_NE(message.find("bad.yaml"), std::string::npos) << message;
    EXPECT_NE(message.find(c.key), std::string::npos) << message;
  }
}

TEST(MissionFile, MalformedYamlAndMissingFile) {
  const auto [kind, message] = load_error("start: [0, 0, 1\nwaypoints: {");
  EXPECT_EQ(kind, ErrorKind::kBadInput);
  EXPECT_NE(message.find("bad.yaml"), std::string::npos) << message;
  try {
    (void)load_mission("/nonexistent/mission.yaml");
    ADD_FAILURE() << "no error for a missing file";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kIo);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/mission.yaml"), std::string::npos);
  }
}

TEST(MissionFile, WaypointOutsideTheMapIsNamed) {
  // A 10 × 10 × 5 m map from (−5, −5, 0).
  const map::VoxelGrid grid(map::Index3(40, 40, 20), 0.25, Eigen::Vector3d(-5, -5, 0),
                            map::VoxelState::kFree);
  Mission m = load_mission(write("inside.yaml", kMinimal));
  EXPECT_NO_THROW(check_mission_inside(m, grid, "inside.yaml"));
  m.waypoints.push_back({Eigen::Vector3d(2, 6, 1), 10.0, 0.0});
  try {
    check_mission_inside(m, grid, "inside.yaml");
    ADD_FAILURE() << "no error for a waypoint at y = 6";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kBadInput);
    EXPECT_NE(std::string(e.what()).find("inside.yaml: waypoints[1].position"), std::string::npos)
        << e.what();
  }
  m.waypoints.pop_back();
  m.start_position = {0, 0, 5.0};  // the box is half-open: z = 5 is outside
  EXPECT_THROW(check_mission_inside(m, grid, "inside.yaml"), Error);
}

TEST(MissionFile, TheOwnExamplesParse) {
  for (const char* name : {"power_plant_hop.yaml", "sensor_failure_wind.yaml"}) {
    SCOPED_TRACE(name);
    const Mission m = load_mission(test::repo_path(std::string("examples/missions/") + name));
    EXPECT_FALSE(m.waypoints.empty());
  }
}

}  // namespace
}  // namespace mavnav::sim
