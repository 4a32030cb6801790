// The mission key prior_map (none | full, default full) and the vehicle file's optional
// depth_camera section (old files without it still load with the defaults).
#include <gtest/gtest.h>

#include <sstream>

#include "mavnav/core/error.hpp"
#include "mavnav/core/vehicle.hpp"
#include "mavnav/sim/mission.hpp"

namespace mavnav::sim {
namespace {

Mission from_text(const std::string& text) {
  std::istringstream in(text);
  return read_mission(in, "m.yaml");
}

TEST(PriorMapKey, DefaultsToFullAndReadsNone) {
  const std::string base = "start: [0, 0, 1]\nwaypoints:\n  - {position: [1, 0, 1]}\n";
  EXPECT_TRUE(from_text(base).prior_map);
  EXPECT_TRUE(from_text(base + "prior_map: full\n").prior_map);
  EXPECT_FALSE(from_text(base + "prior_map: none\n").prior_map);
  EXPECT_THROW(from_text(base + "prior_map: partial\n"), Error);
  EXPECT_TRUE(make_task("t4.3").prior_map);
}

TEST(PriorMapKey, VehicleDepthCameraSectionIsOptional) {
  std::istringstream old_file("name: firefly\nbody_mass_kg: 1.5\n");
  const VehicleParams v = read_vehicle(old_file, "old.yaml");
  EXPECT_EQ(v.depth_camera.columns, 160);
  EXPECT_EQ(v.depth_camera.rows, 120);
  EXPECT_DOUBLE_EQ(v.depth_camera.max_range_m, 8.0);
  std::istringstream custom("depth_camera:\n  columns: 80\n  max_range_m: 5\n");
  const VehicleParams c = read_vehicle(custom, "c.yaml");
  EXPECT_EQ(c.depth_camera.columns, 80);
  EXPECT_DOUBLE_EQ(c.depth_camera.max_range_m, 5.0);
  std::istringstream bad("depth_camera:\n  lens: fisheye\n");
  EXPECT_THROW(read_vehicle(bad, "b.yaml"), Error);
  std::istringstream inverted("depth_camera:\n  min_range_m: 9\n");
  EXPECT_THROW(read_vehicle(inverted, "i.yaml"), Error);
}

}  // namespace
}  // namespace mavnav::sim
