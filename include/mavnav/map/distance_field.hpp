// The Euclidean distance field: how far every point is from the nearest blocked voxel.
//
// Built once per map and unknown-space policy by an exact separable distance transform
// (Felzenszwalb & Huttenlocher 2012, evaluated at half-voxel offsets so that it measures the
// distance from each voxel centre to the nearest point of a blocked voxel *cube*, not to its
// centre). Everything outside the grid counts as unknown.
//
// Guarantees (world frame, metres):
// - centre_clearance(v): exact distance from v's centre to the nearest blocked cube (rounded toward
//   zero to float), 0 for blocked voxels.
// - clearance(p): a lower bound on the true clearance of any point p, never larger than it and at
//   most √3/2 voxel below it. Two bounds are combined: (a) the true clearance is 1-Lipschitz, so
//   clearance(p) ≥ E(c) − |p − c| for every voxel centre c; (b) for p inside the box spanned by
//   lattice-adjacent centres, clearance(p) ≥ min of E over the box's corners (along each axis the
//   distance to an axis-aligned, lattice-aligned cube is minimised at an end of the interval).
// - segment_clear(a, b, r): true only if every point of segment a→b has clearance ≥ r. First the
//   pre-test E(a) + E(b) − |ab| ≥ 2r (by (a), every point of the segment is then ≥ r from any
//   obstacle), else sphere tracing on bound (a) in open space and bound (b) cell by cell near
//   obstacles; conservative, and exact for segments between lattice-adjacent centres (grid moves).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "mavnav/map/voxel_grid.hpp"

namespace mavnav::map {

// Bytes the distance transform allocates beyond the grid and the field's float per voxel: per
// worker thread, scratch that grows with the grid's longest axis (a 16777216 x 1 x 1 grid needs
// gigabytes). Map loading checks it against the memory limit before anything is allocated.
double distance_transform_scratch_bytes(const Index3& size);

// One voxel's new state in a batch of map changes.
struct VoxelChange {
  Index3 voxel;
  VoxelState state;
};

// Voxels [min, max] (inclusive); empty when any min coordinate exceeds its max.
struct VoxelBox {
  Index3 min = Index3::Constant(1);
  Index3 max = Index3::Zero();
  [[nodiscard]] bool empty() const { return (min.array() > max.array()).any(); }
  [[nodiscard]] std::int64_t voxel_count() const {
    return empty() ? 0
                   : std::int64_t{max.x() - min.x() + 1} * (max.y() - min.y() + 1) *
                         (max.z() - min.z() + 1);
  }
  [[nodiscard]] bool contains(const Index3& v) const {
    return (v.array() >= min.array()).all() && (v.array() <= max.array()).all();
  }
  // The smallest box holding both.
  void extend(const VoxelBox& other);
};

// What one DistanceField::update did.
struct FieldUpdate {
  std::int64_t changed_states = 0;      // voxels whose state changed
  std::int64_t changed_blocking = 0;    // of those, voxels that became blocked or unblocked
  std::int64_t transformed_voxels = 0;  // voxels the local transforms covered (margins included)
  int boxes = 0;                        // local transforms run
  bool full_rebuild = false;            // the batch was cheaper (or only exact) as a full rebuild
  VoxelBox changed;  // every voxel whose clearance may differ lies in this box (empty: none)
};

class DistanceField {
 public:
  // Computes the field; `grid` must outlive the field. Uses all cores (results do not depend on
  // the number of threads).
  DistanceField(const VoxelGrid& grid, UnknownPolicy policy);

  [[nodiscard]] const VoxelGrid& grid() const { return *grid_; }
  [[nodiscard]] UnknownPolicy policy() const { return policy_; }

  // Applies `changes` in order (a later change of the same voxel wins) to `grid`, which must be
  // the grid this field was built on, and updates the field locally. Throws mavnav::Error
  // (kBadInput) before changing anything when `grid` is another grid or a change lies outside it.
  // Afterwards centre_clearances() equals DistanceField(grid, policy()) bit for bit.
  FieldUpdate update(VoxelGrid& grid, std::span<const VoxelChange> changes);
  // 0 after construction; +1 after every update() that changed a voxel's state.
  [[nodiscard]] std::uint64_t generation() const { return generation_; }
  // Where clearances may have changed since the field had `generation`: the union of the boxes
  // of the updates after it (kept for the last kHistory updates); the whole grid when that is
  // further back. Empty when generation == generation().
  [[nodiscard]] VoxelBox changed_since(std::uint64_t generation) const;
  static constexpr std::size_t kHistory = 64;

  [[nodiscard]] float centre_clearance(std::int64_t linear) const { return centre_[linear]; }
  [[nodiscard]] float centre_clearance(const Index3& v) const {
    return centre_[grid_->linear_index(v)];
  }
  // Per-voxel clearances (m), same layout as the grid's states.
  [[nodiscard]] std::span<const float> centre_clearances() const {
    return {centre_.get(), static_cast<std::size_t>(count_)};
  }

  [[nodiscard]] double clearance(const Eigen::Vector3d& p) const;
  // Clearance exact where it matters for a collision verdict at `radius`: where clearance(p) (a
  // bound, conservative by up to √3/2 voxel) proves ≥ radius, that bound; otherwise the exact
  // distance to the nearest blocked voxel cube of the grid within radius + one voxel (a few hundred
  // voxels visited), so a collision is never declared from the bound's slack alone. Space outside
  // the grid is not counted.
  [[nodiscard]] double exact_clearance(const Eigen::Vector3d& p, double radius) const;
  // Gradient of the trilinear interpolation of the centre clearances (points away from obstacles);
  // zero where the field is flat.
  [[nodiscard]] Eigen::Vector3d gradient(const Eigen::Vector3d& p) const;

  [[nodiscard]] bool segment_clear(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   double radius) const;
  // A lower bound on the minimum clearance along a→b (the same bounds, cell by cell).
  [[nodiscard]] double segment_min_clearance(const Eigen::Vector3d& a,
                                             const Eigen::Vector3d& b) const;

 private:
  // Clearance of lattice point v (centre coordinates); outside the grid: 0 under kOccupied,
  // otherwise an extrapolated lower bound from the nearest voxel inside.
  [[nodiscard]] double lattice_clearance(const Index3& v) const;
  // Lower bound of the clearance over the piece u(t) = u0 + t·du, t ∈ [t0, t1], inside one
  // lattice box (centre coordinates); `lo` is the box's lower corner and `degenerate` flags the
  // axes on which the box has zero width.
  [[nodiscard]] double piece_bound(const Eigen::Vector3d& u_start, const Eigen::Vector3d& u_end,
                                   const Index3& lo, const Eigen::Vector3i& width) const;

  template <typename Visitor>
  void walk_cells(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Visitor&& visit) const;

  // Recomputes the field for one group of voxels that became blocked (`inserted`) or unblocked,
  // their states already set; false (nothing written) when the group is better left to a full
  // rebuild.
  bool update_locally(std::span<const std::int64_t> changed, bool inserted, FieldUpdate& report);
  // The box of the voxels whose clearance the group `changed` (states not yet set) may change;
  // false when the flood that finds them grows beyond a quarter of the grid.
  bool affected_box(std::span<const std::int64_t> changed, VoxelBox& affected);
  void rebuild();

  const VoxelGrid* grid_;
  UnknownPolicy policy_;
  std::int64_t count_;
  std::unique_ptr<float[]> centre_;
  std::uint64_t generation_ = 0;
  std::vector<VoxelBox> history_;  // changed box of generation g at history_[(g - 1) % kHistory]
  // Whether some finite clearance reaches kExactVoxels (checked on the first update): there the
  // full transform's float intermediates may round, so only full rebuilds reproduce it.
  bool range_checked_ = false;
  bool beyond_exact_range_ = false;
  std::vector<std::uint64_t> flood_marks_;  // one bit per voxel, all clear between updates
};

// The distance transform itself: squared distances, in voxel units, from each voxel centre to the
// nearest blocked cube (0 for blocked voxels, +inf where nothing is blocked). `blocked_outside`
// adds a blocked layer around the grid. Exposed for tests and benchmarks.
std::vector<float> squared_cube_distance_transform(const VoxelGrid& grid, UnknownPolicy policy,
                                                   bool blocked_outside);

}  // namespace mavnav::map
