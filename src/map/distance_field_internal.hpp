// Internal to the map module: the cube distance transform on any grid, shared by the full build
// (distance_field.cpp) and the local recomputation of incremental updates
// (distance_field_update.cpp), so both run the very same arithmetic.
#pragma once

#include "mavnav/map/voxel_grid.hpp"

namespace mavnav::map::detail {

// Squared cube distances in voxel units into `out` (one float per voxel of `grid`), or with
// `metres` the clearances in metres rounded toward zero, exactly as DistanceField stores them.
void cube_distance_transform_into(const VoxelGrid& grid, UnknownPolicy policy, bool blocked_outside,
                                  bool metres, float* out);

}  // namespace mavnav::map::detail
