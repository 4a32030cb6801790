// Helpers shared by the test suites: data paths, running the CLI, small random grids.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "mavnav/map/generate.hpp"
#include "mavnav/map/voxel_grid.hpp"

namespace mavnav::test {

inline std::filesystem::path shared_data(const std::string& relative) {
  return std::filesystem::path(MAVNAV_SHARED_DATA_DIR) / relative;
}

// True under the sanitizer build (CI's asan leg sets MAVNAV_SANITIZED): tests shrink their work
// there.
inline bool sanitized() {
  return std::getenv("MAVNAV_SANITIZED") != nullptr;
}

// The power plant map bundled in the repository's data folder.
inline std::string bundled_power_plant_map() {
  return (std::filesystem::path(MAVNAV_SOURCE_DIR) / "data/euroc_power_plant_2015.bt").string();
}

inline std::filesystem::path repo_path(const std::string& relative) {
  return std::filesystem::path(MAVNAV_SOURCE_DIR) / relative;
}

// Skips the current test with a message when a file of ../shared/data is missing.
#define MAVNAV_REQUIRE_SHARED(path)                                        \
  do {                                                                     \
    if (!std::filesystem::exists(path)) {                                  \
      GTEST_SKIP() << "shared test data not found: " << (path).string()    \
                   << " (expected ../shared/data next to the repository)"; \
    }                                                                      \
  } while (0)

struct CommandResult {
  int exit_code = -1;
  std::string out;
};

// Runs the mavnav CLI with `arguments` (a shell-quoted string); stdout is captured, stderr is
// appended to it when `merge_stderr`.
inline CommandResult run_cli(const std::string& arguments, bool merge_stderr = false) {
  const std::string command =
      std::string(MAVNAV_CLI_PATH) + " " + arguments + (merge_stderr ? " 2>&1" : " 2>/dev/null");
  CommandResult result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    result.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

// A cup of 0.25 m voxels, full height (30 × 24 × 8), its walls 2 voxels thick, open toward −x (the
// mouth at x = 2 m) and closed at x = 4.5–5 m: a goal beyond the closed end traps a greedy descent
// of the distance to the goal inside it (the harmonic planner's and guidance's local-minimum
// scene).
inline map::VoxelGrid cup_map() {
  map::VoxelGrid grid(map::Index3(30, 24, 8), 0.25, Eigen::Vector3d::Zero(),
                      map::VoxelState::kFree);
  for (int z = 0; z < 8; ++z) {
    for (int y = 6; y < 18; ++y) {
      for (int x = 18; x < 20; ++x)
        grid.set_state(map::Index3(x, y, z), map::VoxelState::kOccupied);
    }
    for (int x = 8; x < 20; ++x) {
      for (const int y : {6, 7, 16, 17})
        grid.set_state(map::Index3(x, y, z), map::VoxelState::kOccupied);
    }
  }
  return grid;
}

inline std::filesystem::path temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "mavnav-tests";
  std::filesystem::create_directories(dir);
  return dir / (std::to_string(::getpid()) + "-" + name);
}

// A random grid with the given fraction of occupied (and unknown) voxels.
inline map::VoxelGrid random_grid(const map::Index3& size, double occupied, double unknown,
                                  std::uint64_t seed, double res = 0.5,
                                  const Eigen::Vector3d& origin = Eigen::Vector3d(-1.0, 2.0, 0.5)) {
  map::VoxelGrid grid(size, res, origin, map::VoxelState::kFree);
  SplitMix64 rng(seed);
  for (std::int64_t i = 0; i < grid.voxel_count(); ++i) {
    const double u = rng.uniform();
    if (u < occupied) {
      grid.set_state(i, map::VoxelState::kOccupied);
    } else if (u < occupied + unknown) {
      grid.set_state(i, map::VoxelState::kUnknown);
    }
  }
  return grid;
}

}  // namespace mavnav::test
