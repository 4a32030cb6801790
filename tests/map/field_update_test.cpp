// Incremental distance-field updates: after every batch the field must equal a full rebuild of the
// same grid bit for bit (the rebuild itself is checked against brute force in
// distance_field_test.cpp and distance_transform_reference_test.cpp), and every voxel whose
// clearance changed must lie in the reported box.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "mavnav/core/error.hpp"
#include "mavnav/core/random.hpp"
#include "mavnav/map/distance_field.hpp"
#include "mavnav/map/map_io.hpp"
#include "mavnav/map/scan_update.hpp"
#include "test_support.hpp"

namespace mavnav::map {
namespace {

// Number of voxels whose stored clearance differs bit for bit from a fresh build on a copy.
std::int64_t differences_from_rebuild(const DistanceField& field) {
  const VoxelGrid copy = field.grid();
  const DistanceField rebuilt(copy, field.policy());
  const auto a = field.centre_clearances();
  const auto b = rebuilt.centre_clearances();
  std::int64_t differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(&a[i], &b[i], sizeof(float)) != 0) ++differ;
  }
  return differ;
}

VoxelState random_state(SplitMix64& rng) {
  return static_cast<VoxelState>(rng.integer(0, 2));
}

// One random batch: a box set to one state, scattered voxels, a stretch of the grid's border, or
// a mix, in random order (later changes of a voxel win).
std::vector<VoxelChange> random_batch(const VoxelGrid& grid, SplitMix64& rng) {
  const Index3 n = grid.size();
  std::vector<VoxelChange> batch;
  const auto random_voxel = [&] {
    return Index3(rng.integer(0, n.x() - 1), rng.integer(0, n.y() - 1), rng.integer(0, n.z() - 1));
  };
  const int kind = rng.integer(0, 3);
  if (kind == 0 || kind == 3) {
    const Index3 a = random_voxel();
    const Index3 extent(rng.integer(0, 4), rng.integer(0, 4), rng.integer(0, 4));
    const VoxelState s = random_state(rng);
    for (int z = a.z(); z <= std::min(a.z() + extent.z(), n.z() - 1); ++z) {
      for (int y = a.y(); y <= std::min(a.y() + extent.y(), n.y() - 1); ++y) {
        for (int x = a.x(); x <= std::min(a.x() + extent.x(), n.x() - 1); ++x) {
          batch.push_back({Index3(x, y, z), s});
        }
      }
    }
  }
  if (kind == 1 || kind == 3) {
    const int count = rng.integer(1, 30);
    for (int i = 0; i < count; ++i) batch.push_back({random_voxel(), random_state(rng)});
  }
  if (kind == 2 || kind == 3) {
    // Voxels on the border: one coordinate at 0 or n − 1.
    const int count = rng.integer(1, 20);
    for (int i = 0; i < count; ++i) {
      Index3 v = random_voxel();
      const int axis = rng.integer(0, 2);
      v[axis] = rng.integer(0, 1) == 0 ? 0 : n[axis] - 1;
      batch.push_back({v, random_state(rng)});
    }
  }
  return batch;
}

struct Case {
  Index3 size;
  double occupied;
  double unknown;
};

TEST(FieldUpdate, RandomBatchesEqualAFullRebuild) {
  const std::vector<Case> cases = {
      {{1, 1, 1}, 0.0, 0.0},     {{7, 1, 1}, 0.1, 0.1},       {{1, 9, 4}, 0.1, 0.2},
      {{5, 6, 7}, 0.0, 0.0},     {{12, 10, 8}, 0.05, 0.05},   {{17, 9, 6}, 0.3, 0.2},
      {{20, 20, 20}, 0.01, 0.0}, {{40, 30, 20}, 0.002, 0.01}, {{40, 30, 20}, 0.05, 0.3},
      {{33, 45, 12}, 0.6, 0.1},  {{48, 48, 16}, 0.0, 0.0},
  };
  const int batches = test::sanitized() ? 8 : 25;
  std::int64_t local_updates = 0;
  std::int64_t full_rebuilds = 0;
  std::uint64_t seed = 1;
  for (const Case& c : cases) {
    for (const UnknownPolicy policy : {UnknownPolicy::kOccupied, UnknownPolicy::kFree}) {
      ++seed;
      VoxelGrid grid = test::random_grid(c.size, c.occupied, c.unknown, seed);
      DistanceField field(grid, policy);
      SplitMix64 rng(seed * 7919);
      for (int b = 0; b < batches; ++b) {
        const std::vector<float> before(field.centre_clearances().begin(),
                                        field.centre_clearances().end());
        const std::vector<VoxelChange> batch = random_batch(grid, rng);
        // What the grid must look like afterwards: the changes applied in order.
        VoxelGrid expected = grid;
        for (const VoxelChange& change : batch) expected.set_state(change.voxel, change.state);
        const FieldUpdate report = field.update(grid, batch);
        ASSERT_TRUE(
            std::equal(grid.states().begin(), grid.states().end(), expected.states().begin()));
        ASSERT_EQ(differences_from_rebuild(field), 0)
            << "size " << c.size.transpose() << ", policy " << to_string(policy) << ", batch " << b;
        // Every voxel whose clearance changed lies in the reported box.
        const auto after = field.centre_clearances();
        for (std::int64_t i = 0; i < grid.voxel_count(); ++i) {
          if (std::memcmp(&before[i], &after[i], sizeof(float)) != 0) {
            ASSERT_TRUE(report.changed.contains(grid.index_from_linear(i)))
                << "voxel " << grid.index_from_linear(i).transpose() << " changed outside the box";
          }
        }
        if (report.changed_blocking > 0) {
          (report.full_rebuild ? full_rebuilds : local_updates) += 1;
        }
      }
    }
  }
  // Both ways of updating were exercised, the local one on many batches (> 100 of the 550 with 25
  // batches per case; 24 of 176 under the sanitizers' 8).
  EXPECT_GT(local_updates, 2 * batches);
  EXPECT_GT(full_rebuilds, 0);
}

TEST(FieldUpdate, InsertionsIntoEmptySpaceAndClearingEverything) {
  for (const UnknownPolicy policy : {UnknownPolicy::kOccupied, UnknownPolicy::kFree}) {
    VoxelGrid grid(Index3(30, 20, 10), 0.2, Eigen::Vector3d::Zero(), VoxelState::kFree);
    DistanceField field(grid, policy);
    // kFree: every clearance is +inf until the first obstacle.
    field.update(grid, std::vector<VoxelChange>{{Index3(3, 4, 5), VoxelState::kOccupied}});
    EXPECT_EQ(differences_from_rebuild(field), 0);
    field.update(grid, std::vector<VoxelChange>{{Index3(29, 19, 9), VoxelState::kUnknown},
                                                {Index3(0, 0, 0), VoxelState::kOccupied}});
    EXPECT_EQ(differences_from_rebuild(field), 0);
    // Back to nothing blocked.
    field.update(grid, std::vector<VoxelChange>{{Index3(3, 4, 5), VoxelState::kFree},
                                                {Index3(29, 19, 9), VoxelState::kFree},
                                                {Index3(0, 0, 0), VoxelState::kFree}});
    EXPECT_EQ(differences_from_rebuild(field), 0);
    EXPECT_EQ(field.generation(), 3U);
  }
}

TEST(FieldUpdate, GenerationAndChangedBoxes) {
  VoxelGrid grid = test::random_grid(Index3(30, 30, 30), 0.05, 0.0, 5);
  DistanceField field(grid, UnknownPolicy::kOccupied);
  EXPECT_EQ(field.generation(), 0U);
  EXPECT_TRUE(field.changed_since(0).empty());
  // A change to the state a voxel already has changes nothing.
  const Index3 v(15, 15, 15);
  FieldUpdate same = field.update(grid, std::vector<VoxelChange>{{v, grid.state(v)}});
  EXPECT_EQ(same.changed_states, 0);
  EXPECT_EQ(field.generation(), 0U);
  const VoxelState flipped =
      grid.state(v) == VoxelState::kOccupied ? VoxelState::kFree : VoxelState::kOccupied;
  const FieldUpdate one = field.update(grid, std::vector<VoxelChange>{{v, flipped}});
  EXPECT_EQ(one.changed_states, 1);
  EXPECT_EQ(one.changed_blocking, 1);
  EXPECT_EQ(field.generation(), 1U);
  EXPECT_TRUE(one.changed.contains(v));
  EXPECT_LT(one.changed.voxel_count(), grid.voxel_count());
  const Index3 w(2, 3, 4);
  const VoxelState w_flipped =
      grid.state(w) == VoxelState::kOccupied ? VoxelState::kFree : VoxelState::kOccupied;
  field.update(grid, std::vector<VoxelChange>{{w, w_flipped}});
  const VoxelBox both = field.changed_since(0);
  EXPECT_TRUE(both.contains(v));
  EXPECT_TRUE(both.contains(w));
  EXPECT_TRUE(field.changed_since(2).empty());
  EXPECT_EQ(differences_from_rebuild(field), 0);
}

TEST(FieldUpdate, BadBatchesChangeNothing) {
  VoxelGrid grid = test::random_grid(Index3(8, 8, 8), 0.1, 0.1, 3);
  VoxelGrid other = grid;
  DistanceField field(grid, UnknownPolicy::kOccupied);
  const std::vector<VoxelState> before(grid.states().begin(), grid.states().end());
  const std::vector<VoxelChange> outside = {{Index3(1, 1, 1), VoxelState::kFree},
                                            {Index3(8, 0, 0), VoxelState::kFree}};
  EXPECT_THROW(field.update(grid, outside), Error);
  EXPECT_THROW(field.update(other, std::vector<VoxelChange>{{Index3(1, 1, 1), VoxelState::kFree}}),
               Error);
  const std::vector<VoxelChange> bad_state = {{Index3(1, 1, 1), static_cast<VoxelState>(7)}};
  EXPECT_THROW(field.update(grid, bad_state), Error);
  EXPECT_TRUE(std::equal(before.begin(), before.end(), grid.states().begin()));
  EXPECT_EQ(field.generation(), 0U);
}

TEST(ScanChanges, RaysCarveFreeAndEndPointsAreOccupied) {
  // A row of 10 unknown voxels of 1 m from x = 0; the sensor at voxel 0's centre.
  VoxelGrid grid(Index3(10, 1, 1), 1.0, Eigen::Vector3d::Zero(), VoxelState::kUnknown);
  const Eigen::Vector3d sensor(0.5, 0.5, 0.5);
  const std::vector<Eigen::Vector3d> hit = {Eigen::Vector3d(5.2, 0.5, 0.5)};
  std::vector<VoxelChange> changes = scan_changes(grid, sensor, hit, ScanOptions{8.0});
  ASSERT_EQ(changes.size(), 6U);
  for (int x = 0; x < 5; ++x) {
    EXPECT_EQ(changes[x].voxel, Index3(x, 0, 0));
    EXPECT_EQ(changes[x].state, VoxelState::kFree);
  }
  EXPECT_EQ(changes[5].voxel, Index3(5, 0, 0));
  EXPECT_EQ(changes[5].state, VoxelState::kOccupied);
  // Beyond the range: free up to 3 m, no hit. A second ray through voxel 2 ending there: occupied
  // wins.
  const std::vector<Eigen::Vector3d> far = {Eigen::Vector3d(9.5, 0.5, 0.5),
                                            Eigen::Vector3d(2.5, 0.5, 0.5)};
  changes = scan_changes(grid, sensor, far, ScanOptions{3.0});
  ASSERT_EQ(changes.size(), 4U);
  EXPECT_EQ(changes[2].voxel, Index3(2, 0, 0));
  EXPECT_EQ(changes[2].state, VoxelState::kOccupied);
  EXPECT_EQ(changes[3].voxel, Index3(3, 0, 0));
  EXPECT_EQ(changes[3].state, VoxelState::kFree);
  // Voxels already in their state are not returned.
  grid.set_state(Index3(1, 0, 0), VoxelState::kFree);
  changes = scan_changes(grid, sensor, hit, ScanOptions{8.0});
  EXPECT_EQ(changes.size(), 5U);
  const std::vector<Eigen::Vector3d> nan = {Eigen::Vector3d(NAN, 0.0, 0.0)};
  EXPECT_THROW(scan_changes(grid, sensor, nan), Error);
}

TEST(ScanChanges, DiagonalRayVisitsAConnectedChain) {
  VoxelGrid grid(Index3(20, 20, 20), 0.5, Eigen::Vector3d(-1.0, -2.0, 0.0), VoxelState::kUnknown);
  const Eigen::Vector3d sensor(0.13, 0.71, 1.37);
  const std::vector<Eigen::Vector3d> end = {Eigen::Vector3d(6.9, 5.3, 8.1)};
  const std::vector<VoxelChange> changes = scan_changes(grid, sensor, end, ScanOptions{100.0});
  // Every voxel the segment passes through, checked against dense sampling of the segment.
  std::vector<std::int64_t> sampled;
  for (int i = 0; i <= 200000; ++i) {
    const Eigen::Vector3d p = sensor + (end[0] - sensor) * (i / 200000.0);
    const Index3 v = grid.index_of(p);
    if (grid.contains(v)) sampled.push_back(grid.linear_index(v));
  }
  std::sort(sampled.begin(), sampled.end());
  sampled.erase(std::unique(sampled.begin(), sampled.end()), sampled.end());
  std::vector<std::int64_t> walked;
  for (const VoxelChange& c : changes) walked.push_back(grid.linear_index(c.voxel));
  // Sampling can miss a voxel the segment only clips; it never finds one the walk skipped.
  for (const std::int64_t s : sampled) {
    EXPECT_TRUE(std::binary_search(walked.begin(), walked.end(), s));
  }
  EXPECT_LE(walked.size(), sampled.size() + 4);
}

// A depth camera looking along +x from `sensor` rotated by `yaw`: rays on a pixel grid, each
// ending on the first occupied voxel of `truth` (a point just inside it) or at `range`.
std::vector<Eigen::Vector3d> simulated_scan(const VoxelGrid& truth, const Eigen::Vector3d& sensor,
                                            double yaw, int columns, int rows, double range) {
  std::vector<Eigen::Vector3d> points;
  const double step = 0.25 * truth.resolution();
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      const double az = yaw + (c / double(columns - 1) - 0.5) * (M_PI / 2);
      const double el = (r / double(rows - 1) - 0.5) * (M_PI / 3);
      const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                std::sin(el));
      Eigen::Vector3d end = sensor + dir * (range + 1.0);
      for (double t = 0.0; t < range; t += step) {
        const Eigen::Vector3d p = sensor + t * dir;
        const Index3 v = truth.index_of(p);
        if (truth.contains(v) && truth.state(v) == VoxelState::kOccupied) {
          end = p;
          break;
        }
      }
      points.push_back(end);
    }
  }
  return points;
}

TEST(FieldUpdate, SimulatedScansOnThePowerPlantEqualAFullRebuild) {
  const LoadedMap loaded = load_map(test::bundled_power_plant_map());
  const VoxelGrid& truth = loaded.grid;
  const int scans = test::sanitized() ? 1 : 4;
  for (const UnknownPolicy policy : {UnknownPolicy::kOccupied, UnknownPolicy::kFree}) {
    // The map as a vehicle would have it: the truth with a 16 m box around the flight unknown
    // (scans uncover it) and a false obstacle slab (scans carve it away).
    VoxelGrid grid = truth;
    const Eigen::Vector3d centre(0.0, 0.0, 3.0);
    for (std::int64_t i = 0; i < grid.voxel_count(); ++i) {
      const Eigen::Vector3d p = grid.centre(grid.index_from_linear(i));
      if ((p - centre).cwiseAbs().maxCoeff() < 8.0) grid.set_state(i, VoxelState::kUnknown);
      if (std::abs(p.x() - 4.0) < 0.3 && std::abs(p.y()) < 3.0 && std::abs(p.z() - 3.0) < 2.0) {
        grid.set_state(i, VoxelState::kOccupied);
      }
    }
    DistanceField field(grid, policy);
    int local = 0;
    for (int s = 0; s < scans; ++s) {
      const Eigen::Vector3d sensor = centre + Eigen::Vector3d(-2.0 + s, 0.3 * s, 0.0);
      const std::vector<Eigen::Vector3d> points =
          simulated_scan(truth, sensor, 0.4 * s, 64, 48, 8.0);
      const std::vector<VoxelChange> changes = scan_changes(grid, sensor, points);
      const FieldUpdate report = field.update(grid, changes);
      EXPECT_GT(report.changed_states, 0);
      if (!report.full_rebuild) ++local;
      ASSERT_EQ(differences_from_rebuild(field), 0) << "scan " << s << ", " << to_string(policy);
    }
    EXPECT_GT(local, 0);
  }
}

}  // namespace
}  // namespace mavnav::map
