// The on-board depth camera of flights without a prior map: a forward-looking pinhole grid of rays
// (body x forward, y left, z up) cast exactly against the TRUE map, voxel by voxel (Amanatides &
// Woo's traversal, so a ray reports the distance at which it enters the first occupied cube), and
// against the ground plane z = 0 the judge also counts as an obstacle. Noise grows with range²
// (stereo-like), some rays drop out; deterministic for a seed (SplitMix64 through GaussianNoise).
//
// Ranges: a finite value in [min, max] is a return; +inf means nothing within max range (free
// space up to it); 0 means no measurement (dropout, or a surface closer than min range). A consumer
// treats anything else (NaN, negative, finite out of range) as corrupt data.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "mavnav/core/vehicle.hpp"
#include "mavnav/map/voxel_grid.hpp"
#include "mavnav/sim/dynamics.hpp"
#include "mavnav/sim/noise.hpp"

namespace mavnav::sim {

struct DepthScan {
  double t_s = 0.0;
  // Camera pose (camera frame = body frame) as the vehicle knows it: the state estimate.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();
  int columns = 0;
  int rows = 0;
  std::vector<float> ranges;  // row-major, rows × columns
};

// Distance along the unit ray o + t·d, t ∈ [0, max_t], at which it first enters an occupied voxel
// of `grid` (space outside the grid is free) or meets the plane z = 0; nullopt when nothing does.
std::optional<double> cast_ray(const map::VoxelGrid& grid, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& direction, double max_t);

class DepthCamera {
 public:
  // Throws mavnav::Error(kBadInput) on non-physical parameters.
  DepthCamera(const DepthCameraParams& params, std::uint64_t seed);
  [[nodiscard]] const DepthCameraParams& params() const { return params_; }
  // Unit ray directions in the body frame, row-major (row 0 at the top, column 0 on the left).
  [[nodiscard]] const std::vector<Eigen::Vector3d>& directions() const { return directions_; }
  // One frame from the true pose `truth` against the true map; the scan is stamped with the
  // estimated pose `believed` (what a mapper on board would use).
  DepthScan capture(double t_s, const RigidBodyState& truth, const RigidBodyState& believed,
                    const map::VoxelGrid* world);

 private:
  DepthCameraParams params_;
  std::vector<Eigen::Vector3d> directions_;
  GaussianNoise noise_;
};

}  // namespace mavnav::sim
