// The live map: one frame of a wall carves free space up to it and marks the voxels it enters
// occupied, nothing behind; bad frames (corrupt ranges, stale stamps, a frozen camera, a broken
// pose) are counted by reason and leave the map as it was.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mavnav/map/live_map.hpp"

namespace mavnav::map {
namespace {

// Rays fanned in the x–y plane, ±30° around +x, from (0.55, 2.05, 1.05) in a 4 m cube at 0.1 m:
// a wall at x = 3 m lies 2.45 m ahead along +x.
struct Fan {
  std::vector<Eigen::Vector3d> directions;
  std::vector<float> ranges;
  Eigen::Vector3d origin{0.55, 2.05, 1.05};
  Fan() {
    for (int i = -30; i <= 30; ++i) {
      const double a = i * M_PI / 180.0;
      directions.emplace_back(std::cos(a), std::sin(a), 0.0);
      ranges.push_back(static_cast<float>(2.45 / std::cos(a)));
    }
  }
  [[nodiscard]] RangeScanView view(double t) const {
    RangeScanView v;
    v.t_s = t;
    v.origin = origin;
    v.directions = directions;
    v.ranges = ranges;
    v.min_range_m = 0.3;
    v.max_range_m = 8.0;
    return v;
  }
};

TEST(LiveMap, CarvesFreeSpaceAndMarksTheSurface) {
  LiveMap live(Index3(40, 40, 20), 0.1, Eigen::Vector3d(0, 0, 1e-3 + 0.5));  // no ground layer
  Fan fan;
  const ScanUpdate u = live.integrate(fan.view(0.1));
  ASSERT_EQ(u.skipped, ScanSkip::kNone);
  EXPECT_EQ(u.rays, 61);
  const VoxelGrid& g = live.grid();
  const Index3 ahead = g.index_of(fan.origin + Eigen::Vector3d(1.0, 0, 0));
  EXPECT_EQ(g.state(ahead), VoxelState::kFree);
  EXPECT_EQ(g.state(g.index_of(fan.origin)), VoxelState::kFree);
  // The wall voxel the central ray enters (x ∈ [3.0, 3.1)) is occupied; beyond it, unknown.
  EXPECT_EQ(g.state(g.index_of({3.05, 2.05, 1.05})), VoxelState::kOccupied);
  EXPECT_EQ(g.state(g.index_of({3.45, 2.05, 1.05})), VoxelState::kUnknown);
  // Just before the wall, free.
  EXPECT_EQ(g.state(g.index_of({2.95, 2.05, 1.05})), VoxelState::kFree);
  // Off the fan's plane nothing was seen.
  EXPECT_EQ(g.state(g.index_of({1.55, 2.05, 1.55})), VoxelState::kUnknown);
  EXPECT_FALSE(u.newly_occupied.empty());
  for (const std::int64_t v : u.newly_occupied) {
    EXPECT_NEAR(g.centre(g.index_from_linear(v)).x(), 3.05, 0.11);  // x = 3.05 or, at 30°, 3.15
  }
}

TEST(LiveMap, NoReturnCarvesToMaxRangeAndDropoutsAreIgnored) {
  LiveMap live(Index3(100, 40, 20), 0.1, Eigen::Vector3d(0, 0, 0.5));
  Fan fan;
  std::fill(fan.ranges.begin(), fan.ranges.end(), std::numeric_limits<float>::infinity());
  fan.ranges[0] = 0.0f;  // a dropout
  const ScanUpdate u = live.integrate(fan.view(0.1));
  ASSERT_EQ(u.skipped, ScanSkip::kNone);
  EXPECT_EQ(u.rays, 60);
  EXPECT_TRUE(u.newly_occupied.empty());
  EXPECT_EQ(live.grid().state(live.grid().index_of(fan.origin + Eigen::Vector3d(7.9, 0, 0))),
            VoxelState::kFree);
}

TEST(LiveMap, GroundLayerStartsOccupiedAndStaysSo) {
  LiveMap live(Index3(40, 40, 20), 0.1, Eigen::Vector3d::Zero());
  EXPECT_EQ(live.grid().state(Index3(5, 5, 0)), VoxelState::kOccupied);
  EXPECT_EQ(live.grid().state(Index3(5, 5, 1)), VoxelState::kUnknown);
  EXPECT_EQ(live.known_voxels(), 40 * 40);
}

TEST(LiveMap, BadScansAreCountedAndSkipped) {
  LiveMap live(Index3(40, 40, 20), 0.1, Eigen::Vector3d(0, 0, 0.5));
  Fan fan;
  ASSERT_EQ(live.integrate(fan.view(1.0)).skipped, ScanSkip::kNone);
  const std::int64_t known = live.known_voxels();
  const std::vector<VoxelState> before(live.grid().states().begin(), live.grid().states().end());

  // A frozen camera: the same frame again, with a later stamp.
  EXPECT_EQ(live.integrate(fan.view(1.1)).skipped, ScanSkip::kFrozen);
  // A stamp that does not advance.
  Fan moved = fan;
  moved.ranges[3] += 0.01f;
  EXPECT_EQ(live.integrate(moved.view(1.1)).skipped, ScanSkip::kStale);
  EXPECT_EQ(live.integrate(moved.view(0.5)).skipped, ScanSkip::kStale);
  // Corrupt ranges: NaN, negative, finite beyond max range, below min range.
  for (const float bad : {std::numeric_limits<float>::quiet_NaN(), -1.0f, 9.0f, 0.1f}) {
    Fan corrupt = moved;
    corrupt.ranges[10] = bad;
    static double t = 2.0;
    t += 0.1;
    EXPECT_EQ(live.integrate(corrupt.view(t)).skipped, ScanSkip::kCorrupt) << bad;
  }
  // A broken pose.
  RangeScanView broken = moved.view(5.0);
  broken.origin.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(live.integrate(broken).skipped, ScanSkip::kBadPose);

  EXPECT_EQ(live.scans_integrated(), 1);
  const auto& skipped = live.scans_skipped();
  EXPECT_EQ(skipped[static_cast<std::size_t>(ScanSkip::kFrozen)], 1);
  EXPECT_EQ(skipped[static_cast<std::size_t>(ScanSkip::kStale)], 2);
  EXPECT_EQ(skipped[static_cast<std::size_t>(ScanSkip::kCorrupt)], 4);
  EXPECT_EQ(skipped[static_cast<std::size_t>(ScanSkip::kBadPose)], 1);
  EXPECT_EQ(live.known_voxels(), known);
  EXPECT_TRUE(std::equal(before.begin(), before.end(), live.grid().states().begin()));
  // A good frame afterwards is integrated again.
  Fan fresh = moved;
  fresh.ranges[5] += 0.01f;
  EXPECT_EQ(live.integrate(fresh.view(6.0)).skipped, ScanSkip::kNone);
}

}  // namespace
}  // namespace mavnav::map
