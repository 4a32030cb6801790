// Map changes from one depth scan: which voxels a scan's rays show to be free or occupied.
//
// The batch it returns is what DistanceField::update takes, so an online mapper can feed each scan
// into the grid and the field (and through the field's generation, the planners' caches) without
// a rebuild. Rays are walked voxel by voxel (Amanatides & Woo 1987) in the grid's own convention
// (half-open cubes); parts of rays outside the grid are ignored.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "mavnav/map/distance_field.hpp"
#include "mavnav/map/voxel_grid.hpp"

namespace mavnav::map {

struct ScanOptions {
  // End points farther than this from the sensor carve free space up to this range, without a hit.
  double max_range_m = 8.0;
};

// Voxels the rays sensor → end point pass through become free, the voxel holding each end point
// occupied (occupied wins over a ray passing through). Returns only the voxels whose state would
// change, sorted by linear index. Throws mavnav::Error (kBadInput) for a non-finite sensor
// position, end point or range.
std::vector<VoxelChange> scan_changes(const VoxelGrid& grid, const Eigen::Vector3d& sensor,
                                      std::span<const Eigen::Vector3d> end_points,
                                      const ScanOptions& options = {});

}  // namespace mavnav::map
