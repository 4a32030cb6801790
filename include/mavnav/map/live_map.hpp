// The map a vehicle builds while it flies: depth scans integrated into an occupancy grid with
// free-space carving and log-odds, on the VoxelGrid layout (same voxels as the planner's fields).
//
// Every ray walks the voxels from the sensor to its end point (Amanatides & Woo): the voxels it
// crosses are updated as misses, the voxel a quarter voxel behind the measured surface as a hit
// (a return lies on the face of the cube it enters); a ray with no return within max range carves
// free space up to max range. Each voxel is updated at most once per scan, hits winning over
// misses (OctoMap's insertPointCloud rule), with OctoMap's default probabilities (hit 0.7, miss
// 0.4, clamped to [0.12, 0.97], occupied above 0.5). Voxels never observed stay unknown.
//
// Bad data is counted and skipped, never integrated: a scan whose stamp does not advance, whose
// ranges are bit-identical to the previous one (a frozen camera: impossible with real noise),
// whose pose is not finite, or with any corrupt range (NaN, negative, finite outside
// [min, max]). Ranges: finite in [min, max] a return, +inf nothing within max range, 0 no
// measurement (dropout) — the sim::DepthCamera convention.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "mavnav/map/voxel_grid.hpp"

namespace mavnav::map {

struct RangeScanView {
  double t_s = 0.0;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // sensor → world
  std::span<const Eigen::Vector3d> directions;                   // unit, sensor frame
  std::span<const float> ranges;
  double min_range_m = 0.0;
  double max_range_m = 0.0;
};

enum class ScanSkip : std::uint8_t { kNone, kStale, kFrozen, kBadPose, kCorrupt };
inline constexpr std::size_t kScanSkipReasons = 5;
const char* to_string(ScanSkip reason);

struct ScanUpdate {
  ScanSkip skipped = ScanSkip::kNone;
  std::int64_t rays = 0;                     // rays integrated (dropouts excluded)
  std::int64_t updated = 0;                  // voxels updated
  std::vector<std::int64_t> newly_occupied;  // linear indices that became occupied
  std::vector<std::int64_t> newly_free;      // linear indices that were occupied, now free
};

struct LiveMapOptions {
  double hit_log_odds = 0.8472978603872037;    // log(0.7 / 0.3)
  double miss_log_odds = -0.4054651081081644;  // log(0.4 / 0.6)
  double min_log_odds = -1.9924301646902063;   // log(0.12 / 0.88)
  double max_log_odds = 3.4760986898352724;    // log(0.97 / 0.03)
  // The ground the vehicle stands on is known: the bottom voxel layer starts occupied when the
  // grid starts at z = 0 (the judge's ground plane), as in pipeline::empty_world.
  bool ground_layer_occupied = true;
};

class LiveMap {
 public:
  // An all-unknown map with the geometry (size, resolution, origin) of `like`.
  LiveMap(const Index3& size, double resolution, const Eigen::Vector3d& origin,
          LiveMapOptions options = {});

  [[nodiscard]] const VoxelGrid& grid() const { return grid_; }
  [[nodiscard]] float log_odds(std::int64_t linear) const { return log_odds_[linear]; }

  // Validates and integrates one scan; see the header comment for what is skipped.
  ScanUpdate integrate(const RangeScanView& scan);

  [[nodiscard]] std::int64_t scans_integrated() const { return integrated_; }
  [[nodiscard]] const std::array<std::int64_t, kScanSkipReasons>& scans_skipped() const {
    return skipped_;
  }
  [[nodiscard]] std::int64_t known_voxels() const { return known_; }

 private:
  ScanSkip validate(const RangeScanView& scan) const;

  VoxelGrid grid_;
  LiveMapOptions options_;
  std::vector<float> log_odds_;
  std::vector<std::uint32_t> stamp_;  // scan number of the last update (one update per scan)
  std::vector<std::uint32_t> seen_;   // scan number that last queued the voxel as a miss
  std::vector<std::int64_t> hits_;
  std::vector<std::int64_t> misses_;
  std::vector<float> previous_ranges_;
  double previous_t_s_ = -std::numeric_limits<double>::infinity();
  bool has_previous_ = false;
  std::uint32_t scan_number_ = 0;
  std::int64_t integrated_ = 0;
  std::array<std::int64_t, kScanSkipReasons> skipped_{};
  std::int64_t known_ = 0;
  std::int64_t pinned_ = 0;  // voxels below this linear index (the ground layer) never change
};

}  // namespace mavnav::map
