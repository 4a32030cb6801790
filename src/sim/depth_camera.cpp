#include "mavnav/sim/depth_camera.hpp"

#include <cmath>
#include <limits>

#include "mavnav/core/error.hpp"

namespace mavnav::sim {

std::optional<double> cast_ray(const map::VoxelGrid& grid, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& direction, double max_t) {
  std::optional<double> best;
  if (direction.z() < 0.0) {
    const double t = -origin.z() / direction.z();
    if (t >= 0.0 && t <= max_t) best = t;
  } else if (origin.z() <= 0.0) {
    best = 0.0;
  }
  if (grid.empty()) return best;
  const double limit = best.value_or(max_t);
  // Clip to the grid's box (slabs).
  double t0 = 0.0;
  double t1 = limit;
  const Eigen::Vector3d lo = grid.bounds_min();
  const Eigen::Vector3d hi = grid.bounds_max();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(direction[a]) < 1e-15) {
      if (origin[a] < lo[a] || origin[a] >= hi[a]) return best;
      continue;
    }
    double ta = (lo[a] - origin[a]) / direction[a];
    double tb = (hi[a] - origin[a]) / direction[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return best;
  const double res = grid.resolution();
  const Eigen::Vector3d entry = origin + t0 * direction;
  map::Index3 v;
  Eigen::Vector3d t_max;
  Eigen::Vector3d t_delta;
  map::Index3 step;
  for (int a = 0; a < 3; ++a) {
    v[a] =
        std::clamp(static_cast<int>(std::floor((entry[a] - lo[a]) / res)), 0, grid.size()[a] - 1);
    if (direction[a] > 0.0) {
      step[a] = 1;
      t_max[a] = (lo[a] + (v[a] + 1) * res - origin[a]) / direction[a];
      t_delta[a] = res / direction[a];
    } else if (direction[a] < 0.0) {
      step[a] = -1;
      t_max[a] = (lo[a] + v[a] * res - origin[a]) / direction[a];
      t_delta[a] = -res / direction[a];
    } else {
      step[a] = 0;
      t_max[a] = std::numeric_limits<double>::infinity();
      t_delta[a] = std::numeric_limits<double>::infinity();
    }
  }
  double t = t0;
  while (t <= t1) {
    if (grid.state(v) == map::VoxelState::kOccupied) return t;
    int a = 0;
    if (t_max[1] < t_max[a]) a = 1;
    if (t_max[2] < t_max[a]) a = 2;
    t = t_max[a];
    v[a] += step[a];
    if (v[a] < 0 || v[a] >= grid.size()[a]) break;
    t_max[a] += t_delta[a];
  }
  return best;
}

DepthCamera::DepthCamera(const DepthCameraParams& params, std::uint64_t seed)
    : params_(params), noise_(seed) {
  const auto bad = [](double x, double lo, double hi) { return !(x >= lo && x <= hi); };
  if (bad(params.horizontal_fov_rad, 1e-3, 3.0) || bad(params.vertical_fov_rad, 1e-3, 3.0) ||
      params.columns < 1 || params.rows < 1 || params.columns > 4096 || params.rows > 4096 ||
      bad(params.min_range_m, 0.0, 1e3) || bad(params.max_range_m, 1e-3, 1e3) ||
      !(params.min_range_m < params.max_range_m) || bad(params.rate_hz, 0.1, 1e3) ||
      bad(params.noise_per_m2, 0.0, 1.0) || bad(params.dropout_probability, 0.0, 1.0)) {
    throw Error(ErrorKind::kBadInput, "depth camera: non-physical parameters");
  }
  const double half_w = std::tan(0.5 * params.horizontal_fov_rad);
  const double half_h = std::tan(0.5 * params.vertical_fov_rad);
  directions_.reserve(static_cast<std::size_t>(params.columns) * params.rows);
  for (int r = 0; r < params.rows; ++r) {
    const double v = half_h * (1.0 - 2.0 * (r + 0.5) / params.rows);
    for (int c = 0; c < params.columns; ++c) {
      const double u = half_w * (1.0 - 2.0 * (c + 0.5) / params.columns);
      directions_.push_back(Eigen::Vector3d(1.0, u, v).normalized());
    }
  }
}

DepthScan DepthCamera::capture(double t_s, const RigidBodyState& truth,
                               const RigidBodyState& believed, const map::VoxelGrid* world) {
  DepthScan scan;
  scan.t_s = t_s;
  scan.origin = believed.position;
  scan.attitude = believed.attitude;
  scan.columns = params_.columns;
  scan.rows = params_.rows;
  scan.ranges.resize(directions_.size());
  const Eigen::Matrix3d rotation = truth.attitude.toRotationMatrix();
  static const map::VoxelGrid kNoMap;
  const map::VoxelGrid& grid = world ? *world : kNoMap;
  for (std::size_t i = 0; i < directions_.size(); ++i) {
    const std::optional<double> hit =
        cast_ray(grid, truth.position, rotation * directions_[i], params_.max_range_m);
    // Both draws every ray, so the stream does not depend on what the rays hit.
    const double dropout = noise_.uniform();
    const double gaussian = noise_.next();
    if (dropout < params_.dropout_probability) {
      scan.ranges[i] = 0.0f;
    } else if (!hit) {
      scan.ranges[i] = std::numeric_limits<float>::infinity();
    } else {
      const double measured = *hit + gaussian * params_.noise_per_m2 * *hit * *hit;
      scan.ranges[i] = measured < params_.min_range_m   ? 0.0f
                       : measured > params_.max_range_m ? std::numeric_limits<float>::infinity()
                                                        : static_cast<float>(measured);
    }
  }
  return scan;
}

}  // namespace mavnav::sim
