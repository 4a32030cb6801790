// Opens a generated view in headless Chromium (viewer/headless-check.mjs drives it over the
// DevTools protocol) and checks the scene the page built, its console and a screenshot.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "mavnav/view/view.hpp"

namespace mavnav::view {
namespace {

using map::Index3;
using map::VoxelState;

std::string chromium_path() {
  const char* env = std::getenv("MAVNAV_CHROMIUM");
  return env != nullptr && *env != '\0' ? env : "/usr/bin/chromium";
}

std::string run(const std::string& command) {
  std::string output;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return output;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) output.append(buffer, n);
  pclose(pipe);
  return output;
}

TEST(Browser, ViewerBuildsTheExpectedSceneWithoutErrors) {
  if (!std::filesystem::exists(chromium_path()))
    GTEST_SKIP() << chromium_path() << " absent: install Debian's chromium (scripts/install-deps)";
  if (std::system("node --version >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "node absent: install Debian's nodejs (scripts/install-deps)";
  const std::filesystem::path viewer = std::filesystem::path(MAVNAV_SOURCE_DIR) / "viewer";
  ASSERT_TRUE(std::filesystem::exists(viewer / "node_modules/three/build/three.module.js"))
      << "three.js missing: run `npm ci` in " << viewer;

  // Hand-counted scene: a 20×20 ground slab one voxel thick (400 cubes, all exposed from below),
  // a 2×2×6 pillar on it (24, each has an outside face) and a floating 3×3×3 block (27 occupied,
  // its centre hidden: 26 drawn). 450 of 451 occupied voxels are drawn.
  map::VoxelGrid grid(Index3(20, 20, 12), 0.5, Eigen::Vector3d(-5, -5, 0), VoxelState::kFree);
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) grid.set_state(Index3(x, y, 0), VoxelState::kOccupied);
  for (int z = 1; z < 7; ++z)
    for (int y = 4; y < 6; ++y)
      for (int x = 4; x < 6; ++x) grid.set_state(Index3(x, y, z), VoxelState::kOccupied);
  for (int z = 6; z < 9; ++z)
    for (int y = 12; y < 15; ++y)
      for (int x = 12; x < 15; ++x) grid.set_state(Index3(x, y, z), VoxelState::kOccupied);
  ASSERT_EQ(grid.counts().occupied, 451);

  ViewScene scene;
  scene.title = "browser test";
  scene.path = {Eigen::Vector3d(-4, -4, 1), Eigen::Vector3d(0, -3, 2), Eigen::Vector3d(3, 0, 2),
                Eigen::Vector3d(4, 4, 1.5)};
  scene.safety_radius_m = 0.4;
  for (int i = 0; i <= 200; ++i) {
    FlightLogRow row;
    row.t = i * 0.05;
    const double s = i / 200.0;
    row.position = Eigen::Vector3d(-4 + 8 * s, -4 + 8 * s, 1 + std::sin(3 * s));
    row.setpoint = row.position + Eigen::Vector3d(0.05, 0, 0);
    row.velocity = Eigen::Vector3d(0.8, 0.8, 0);
    row.rotor_speeds_rad_s.fill(548);
    scene.flight.rows.push_back(row);
  }
  scene.flight.has_setpoint = scene.flight.has_velocity = scene.flight.has_rotor_speeds = true;
  scene.metrics = flight_metrics(summarize_flight(scene.flight));

  const auto dir = std::filesystem::temp_directory_path() / "mavnav_browser_test";
  std::filesystem::create_directories(dir);
  const auto page = dir / "view.html";
  const ViewStats stats = write_view_file(page, grid, scene, viewer);
  ASSERT_EQ(stats.occupied.instances, 450u);

  const std::string output =
      run("node " + (viewer / "headless-check.mjs").string() + " " + page.string() + " " +
          (dir / "shot.png").string() + " --chromium " + chromium_path() + " 2>/dev/null");
  nlohmann::json result;
  ASSERT_NO_THROW(result = nlohmann::json::parse(output)) << "driver printed: " << output;
  ASSERT_FALSE(result.contains("error")) << result.dump();
  const auto& state = result["state"];
  EXPECT_EQ(state["voxelInstances"], 450);
  EXPECT_EQ(state["voxelLevel"], 1);
  EXPECT_EQ(state["pathPoints"], 4);
  EXPECT_EQ(state["waypointMarkers"], 4);
  EXPECT_EQ(state["flightPoints"], 201);
  EXPECT_EQ(state["trajectoryPoints"], 0);
  EXPECT_TRUE(state["errors"].empty()) << state["errors"].dump();
  EXPECT_TRUE(result["consoleErrors"].empty()) << result["consoleErrors"].dump();
  EXPECT_TRUE(result["exceptions"].empty()) << result["exceptions"].dump();
  // The map, panel and markers cover far more than 2 % of the screenshot; a blank WebGL canvas
  // (only the HTML panels) would still pass that, so the 3D part is checked to add to it below.
  const auto& shot = result["screenshot"];
  const double pixels = shot["width"].get<double>() * shot["height"].get<double>();
  ASSERT_GT(pixels, 0);
  EXPECT_GT(shot["nonBackground"].get<double>() / pixels, 0.05) << shot.dump();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace mavnav::view
