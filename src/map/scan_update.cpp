#include "mavnav/map/scan_update.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "mavnav/core/error.hpp"

namespace mavnav::map {
namespace {

// Calls visit(voxel) for each voxel the segment a → b (voxel units, origin at the grid's corner)
// passes through, in order, b's voxel last; stops early when visit returns false.
template <typename Visit>
void walk_voxels(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Visit&& visit) {
  Index3 v(static_cast<int>(std::floor(a.x())), static_cast<int>(std::floor(a.y())),
           static_cast<int>(std::floor(a.z())));
  const Index3 end(static_cast<int>(std::floor(b.x())), static_cast<int>(std::floor(b.y())),
                   static_cast<int>(std::floor(b.z())));
  const Eigen::Vector3d d = b - a;
  Index3 step;
  Eigen::Vector3d t_max;
  Eigen::Vector3d t_delta;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (d[i] > 0.0) {
      step[i] = 1;
      t_max[i] = (v[i] + 1 - a[i]) / d[i];
      t_delta[i] = 1.0 / d[i];
    } else if (d[i] < 0.0) {
      step[i] = -1;
      t_max[i] = (v[i] - a[i]) / d[i];
      t_delta[i] = -1.0 / d[i];
    } else {
      step[i] = 0;
      t_max[i] = kInf;
      t_delta[i] = kInf;
    }
  }
  // Each step moves one voxel along one axis toward `end`: at most |end − v|₁ steps.
  const std::int64_t steps = (end - v).cwiseAbs().cast<std::int64_t>().sum();
  for (std::int64_t s = 0; s < steps; ++s) {
    if (!visit(v)) return;
    int axis = 0;
    if (t_max[1] < t_max[axis]) axis = 1;
    if (t_max[2] < t_max[axis]) axis = 2;
    // Rounding may point the walk past `end` on an axis already reached: take another axis.
    if (v[axis] == end[axis]) {
      for (int i = 0; i < 3; ++i) {
        if (v[i] != end[i]) axis = i;
      }
    }
    v[axis] += step[axis] != 0 ? step[axis] : (end[axis] > v[axis] ? 1 : -1);
    t_max[axis] += t_delta[axis];
  }
  visit(end);
}

}  // namespace

std::vector<VoxelChange> scan_changes(const VoxelGrid& grid, const Eigen::Vector3d& sensor,
                                      std::span<const Eigen::Vector3d> end_points,
                                      const ScanOptions& options) {
  if (!sensor.allFinite() || !std::isfinite(options.max_range_m) || options.max_range_m < 0.0) {
    throw Error(ErrorKind::kBadInput,
                "scan changes: the sensor position and the maximum range must be finite");
  }
  const double inverse_res = 1.0 / grid.resolution();
  const Eigen::Vector3d a = (sensor - grid.origin()) * inverse_res;
  // Candidates as linear index · 2 + (1 for occupied): sorting puts a voxel's hit after its free.
  std::vector<std::int64_t> candidates;
  for (const Eigen::Vector3d& p : end_points) {
    if (!p.allFinite()) {
      throw Error(ErrorKind::kBadInput, "scan changes: a non-finite end point");
    }
    const Eigen::Vector3d ray = p - sensor;
    const double length = ray.norm();
    const bool hit = length <= options.max_range_m;
    const Eigen::Vector3d end =
        hit ? p : Eigen::Vector3d(sensor + ray * (options.max_range_m / length));
    const Eigen::Vector3d b = (end - grid.origin()) * inverse_res;
    const Index3 last(static_cast<int>(std::floor(b.x())), static_cast<int>(std::floor(b.y())),
                      static_cast<int>(std::floor(b.z())));
    walk_voxels(a, b, [&](const Index3& v) {
      if (!grid.contains(v)) return true;
      const std::int64_t linear = grid.linear_index(v);
      if (hit && v == last) {
        if (grid.state(linear) != VoxelState::kOccupied) candidates.push_back(2 * linear + 1);
      } else if (grid.state(linear) != VoxelState::kFree) {
        candidates.push_back(2 * linear);
      }
      return true;
    });
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<VoxelChange> changes;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (i + 1 < candidates.size() && candidates[i + 1] / 2 == candidates[i] / 2) continue;
    const std::int64_t linear = candidates[i] / 2;
    const VoxelState state = (candidates[i] & 1) != 0 ? VoxelState::kOccupied : VoxelState::kFree;
    changes.push_back({grid.index_from_linear(linear), state});
  }
  return changes;
}

}  // namespace mavnav::map
