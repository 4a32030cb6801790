// The map model: a dense voxel grid in the `world` frame (metres).
//
// Voxel (i,j,k) is the half-open cube [origin + i·res, origin + (i+1)·res) on each axis and its
// centre is origin + (i+½)·res. Every conversion between world points and voxels goes through this
// class, so a query "at a voxel corner instead of its centre" (the seed report's wall-hugging bug)
// cannot be written by accident. Each voxel is free, occupied or unknown; whether unknown space
// blocks motion is decided per query with UnknownPolicy, never baked into the grid.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <vector>

namespace mavnav::map {

using Index3 = Eigen::Vector3i;

enum class VoxelState : std::uint8_t { kFree = 0, kOccupied = 1, kUnknown = 2 };

// How unknown voxels (and everything outside the grid) are treated by a query.
enum class UnknownPolicy : std::uint8_t { kOccupied, kFree };

struct VoxelCounts {
  std::int64_t free = 0;
  std::int64_t occupied = 0;
  std::int64_t unknown = 0;
};

class VoxelGrid {
 public:
  VoxelGrid() = default;
  // A grid of size.x()·size.y()·size.z() voxels, all in state `fill`. Throws mavnav::Error on a
  // non-positive size or resolution or non-finite origin.
  VoxelGrid(const Index3& size, double resolution, const Eigen::Vector3d& origin,
            VoxelState fill = VoxelState::kUnknown);

  [[nodiscard]] const Index3& size() const { return size_; }
  [[nodiscard]] double resolution() const { return resolution_; }
  [[nodiscard]] const Eigen::Vector3d& origin() const { return origin_; }
  [[nodiscard]] std::int64_t voxel_count() const {
    return static_cast<std::int64_t>(size_.x()) * size_.y() * size_.z();
  }
  [[nodiscard]] bool empty() const { return voxel_count() == 0; }

  // World-frame corners of the whole grid: origin and origin + size·res.
  [[nodiscard]] Eigen::Vector3d bounds_min() const { return origin_; }
  [[nodiscard]] Eigen::Vector3d bounds_max() const {
    return origin_ + size_.cast<double>() * resolution_;
  }

  [[nodiscard]] bool contains(const Index3& v) const {
    return v.x() >= 0 && v.y() >= 0 && v.z() >= 0 && v.x() < size_.x() && v.y() < size_.y() &&
           v.z() < size_.z();
  }
  // Linear index with x fastest, then y, then z.
  [[nodiscard]] std::int64_t linear_index(const Index3& v) const {
    return (static_cast<std::int64_t>(v.z()) * size_.y() + v.y()) * size_.x() + v.x();
  }
  [[nodiscard]] Index3 index_from_linear(std::int64_t linear) const;

  // The voxel whose half-open cube contains p (may lie outside the grid; check contains()).
  [[nodiscard]] Index3 index_of(const Eigen::Vector3d& p) const;
  // The centre of voxel v: origin + (v + ½)·res.
  [[nodiscard]] Eigen::Vector3d centre(const Index3& v) const {
    return origin_ + (v.cast<double>().array() + 0.5).matrix() * resolution_;
  }
  // p in continuous voxel-centre coordinates: voxel v's centre maps to exactly v.
  [[nodiscard]] Eigen::Vector3d to_centre_coordinates(const Eigen::Vector3d& p) const {
    return ((p - origin_) / resolution_).array() - 0.5;
  }

  [[nodiscard]] VoxelState state(const Index3& v) const { return states_[linear_index(v)]; }
  [[nodiscard]] VoxelState state(std::int64_t linear) const { return states_[linear]; }
  void set_state(const Index3& v, VoxelState s) { states_[linear_index(v)] = s; }
  void set_state(std::int64_t linear, VoxelState s) { states_[linear] = s; }

  [[nodiscard]] static bool blocks(VoxelState s, UnknownPolicy policy) {
    return s == VoxelState::kOccupied ||
           (s == VoxelState::kUnknown && policy == UnknownPolicy::kOccupied);
  }
  [[nodiscard]] bool blocked(std::int64_t linear, UnknownPolicy policy) const {
    return blocks(states_[linear], policy);
  }

  [[nodiscard]] VoxelCounts counts() const;
  [[nodiscard]] std::span<const VoxelState> states() const { return states_; }
  [[nodiscard]] std::span<VoxelState> states() { return states_; }

  // The sub-grid of the voxels whose cubes intersect `box` (world frame), voxel-aligned with this
  // one. Throws mavnav::Error when the box misses the grid.
  [[nodiscard]] VoxelGrid cropped(const Eigen::AlignedBox3d& box) const;

 private:
  Index3 size_ = Index3::Zero();
  double resolution_ = 1.0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  std::vector<VoxelState> states_;
};

const char* to_string(VoxelState s);
const char* to_string(UnknownPolicy p);

}  // namespace mavnav::map
