// The 3D viewer: turns a map, a planned path, a trajectory and a flight log into one
// self-contained HTML page (three.js and all data inlined, nothing fetched when it is opened) for
// looking at a plan or a flight in a browser. Occupied voxels are drawn as instanced cubes coloured
// by height; voxels hidden on all six sides are dropped, and when the rest still exceed the
// instance budget the map is shown at a coarser level (2, 4, … voxels per cube edge, a cube drawn
// where any of its voxels is occupied) so that maps of millions of voxels stay fluid. All geometry
// is in the `world` frame (metres, z up).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "mavnav/map/voxel_grid.hpp"
#include "mavnav/view/records.hpp"

namespace mavnav::view {

// The front-end sources inlined into every page: the HTML template and viewer script from
// `viewer/`, and three.js from `viewer/node_modules/three/build` (installed by `npm ci`).
struct ViewerAssets {
  std::string template_html;
  std::string viewer_js;
  std::string three_core_js;    // three.core.js (empty for a three.js that ships one module)
  std::string three_module_js;  // three.module.js
};

// Reads the assets below `viewer_dir`. Throws mavnav::Error(kIo) naming the missing file, with a
// hint to run `npm ci` in that folder when three.js is the missing part.
ViewerAssets load_viewer_assets(const std::filesystem::path& viewer_dir);

struct ViewScene {
  std::string title = "mavnav view";
  std::vector<Eigen::Vector3d>
      path;                      // planned waypoints; the first is the start, the last the goal
  double safety_radius_m = 0.0;  // drawn as a tube around the path when positive
  std::vector<TrajectorySample> trajectory;
  FlightLog flight;
  std::vector<Metric> metrics;  // shown in the panel, in order
};

struct ViewOptions {
  std::size_t max_voxel_instances = 1'000'000;  // occupied cubes, after hiding interior voxels
  bool hide_interior = true;
  bool include_unknown = false;  // unknown space as a translucent layer (off until toggled)
  std::size_t max_unknown_instances = 250'000;
  std::size_t max_flight_samples = 20'000;  // longer logs are thinned by a constant stride
  std::size_t max_trajectory_samples = 20'000;
};

// What a layer of cubes ended up as: `level` voxels per cube edge (1 = full resolution).
struct VoxelLayerStats {
  std::size_t instances = 0;
  int level = 1;
};

struct ViewStats {
  VoxelLayerStats occupied;
  VoxelLayerStats unknown;
  std::size_t path_points = 0;
  std::size_t trajectory_points = 0;
  std::size_t flight_points = 0;
  std::size_t bytes = 0;
};

// The cubes of one voxel state at a given level, as cube indices (x, y, z) in units of `level`
// voxels; a cube is kept when one of its voxels has `state` and, with `hide_interior`, one of its
// six face neighbours (in cubes of the same level) has none or lies outside the grid.
std::vector<std::array<std::uint16_t, 3>> visible_cubes(const map::VoxelGrid& grid,
                                                        map::VoxelState state, int level,
                                                        bool hide_interior);

// The smallest power-of-two level whose visible cubes fit `budget` (throws kResourceLimit when
// even one cube per 2^15 voxels does not fit, or the grid exceeds 65535 voxels on an axis at that
// level). The cubes of that level are returned through `cubes`.
int choose_level(const map::VoxelGrid& grid, map::VoxelState state, bool hide_interior,
                 std::size_t budget, std::vector<std::array<std::uint16_t, 3>>& cubes);

// Writes the page to `out`. Throws mavnav::Error(kBadInput) on a non-finite coordinate or an empty
// grid, kIo when `out` fails.
ViewStats write_view_html(std::ostream& out, const map::VoxelGrid& grid, const ViewScene& scene,
                          const ViewerAssets& assets, const ViewOptions& options = {});

// Convenience for `plan --view` and `fly --view`: loads the assets from `viewer_dir` and writes
// the page to `html_path` (throws kIo when it cannot be written).
ViewStats write_view_file(const std::filesystem::path& html_path, const map::VoxelGrid& grid,
                          const ViewScene& scene, const std::filesystem::path& viewer_dir,
                          const ViewOptions& options = {});

// The metrics panel lines for a plan, a trajectory and a flight, with units.
std::vector<Metric> plan_metrics(const PlanRecord& plan);
std::vector<Metric> trajectory_metrics(const std::vector<TrajectorySample>& trajectory);
std::vector<Metric> flight_metrics(const FlightSummary& summary);

}  // namespace mavnav::view
