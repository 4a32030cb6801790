// The optimised distance transform against a straightforward one, bit for bit: the same separable
// definition (x, then y, then z, float storage between passes) but each 1D pass a brute-force
// minimum over every site of the line, O(n²), with no envelopes, tiles, blocks or threads.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "mavnav/map/distance_field.hpp"
#include "test_support.hpp"

namespace mavnav::map {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Squared distance (voxels²) from a voxel centre to the cube `offset` voxels away along one axis.
double axis_kernel(std::int64_t offset) {
  if (offset == 0) return 0.0;
  const double d = double(offset < 0 ? -offset : offset) - 0.5;
  return d * d;
}

// One brute-force 1D pass along `axis`; with `blocked_ends` the voxels just outside the line count
// as blocked (value 0).
void brute_pass(std::vector<float>& d2, const Index3& n, int axis, bool blocked_ends) {
  const Index3 stride(1, n.x(), n.x() * n.y());
  const int len = n[axis];
  std::vector<float> line(static_cast<std::size_t>(len));
  for (int c = 0; c < n[(axis + 2) % 3]; ++c) {
    for (int b = 0; b < n[(axis + 1) % 3]; ++b) {
      Index3 start = Index3::Zero();
      start[(axis + 1) % 3] = b;
      start[(axis + 2) % 3] = c;
      const std::int64_t base = start.dot(stride);
      for (int j = 0; j < len; ++j) line[j] = d2[base + j * stride[axis]];
      for (int j = 0; j < len; ++j) {
        double best = std::numeric_limits<double>::infinity();
        for (int q = 0; q < len; ++q) best = std::min(best, axis_kernel(j - q) + double(line[q]));
        if (blocked_ends) best = std::min({best, axis_kernel(j + 1), axis_kernel(len - j)});
        d2[base + j * stride[axis]] = static_cast<float>(best);
      }
    }
  }
}

std::vector<float> reference_transform(const VoxelGrid& grid, UnknownPolicy policy,
                                       bool blocked_outside) {
  std::vector<float> d2(static_cast<std::size_t>(grid.voxel_count()));
  for (std::int64_t i = 0; i < grid.voxel_count(); ++i) {
    d2[i] = grid.blocked(i, policy) ? 0.0F : kInf;
  }
  for (int axis = 0; axis < 3; ++axis) brute_pass(d2, grid.size(), axis, blocked_outside);
  return d2;
}

// The field's documented rounding: sqrt(d2)·res rounded toward zero to float.
float reference_metres(float d2, double res) {
  if (d2 == kInf) return kInf;
  const double exact = std::sqrt(double(d2)) * res;
  float f = static_cast<float>(exact);
  if (double(f) > exact) f = std::nextafter(f, 0.0F);
  return f;
}

struct ReferenceCase {
  Index3 size;
  double occupied;
  double unknown;
  std::uint64_t seed;
};

class DistanceTransformReference : public ::testing::TestWithParam<ReferenceCase> {};

TEST_P(DistanceTransformReference, SquaredTransformIsBitIdentical) {
  const ReferenceCase& c = GetParam();
  const VoxelGrid grid = test::random_grid(c.size, c.occupied, c.unknown, c.seed);
  for (const UnknownPolicy policy : {UnknownPolicy::kOccupied, UnknownPolicy::kFree}) {
    for (const bool blocked_outside : {true, false}) {
      const std::vector<float> expected = reference_transform(grid, policy, blocked_outside);
      const std::vector<float> got = squared_cube_distance_transform(grid, policy, blocked_outside);
      ASSERT_EQ(got.size(), expected.size());
      int mismatches = 0;
      for (std::size_t i = 0; i < got.size(); ++i) {
        if (std::bit_cast<std::uint32_t>(got[i]) != std::bit_cast<std::uint32_t>(expected[i])) {
          if (++mismatches <= 5) {
            ADD_FAILURE() << "voxel " << grid.index_from_linear(std::int64_t(i)).transpose()
                          << " got " << got[i] << " expected " << expected[i] << " (policy "
                          << int(policy) << ", blocked outside " << blocked_outside << ")";
          }
        }
      }
      EXPECT_EQ(mismatches, 0);
    }
  }
}

TEST_P(DistanceTransformReference, FieldIsBitIdenticalInMetres) {
  const ReferenceCase& c = GetParam();
  const VoxelGrid grid = test::random_grid(c.size, c.occupied, c.unknown, c.seed);
  for (const UnknownPolicy policy : {UnknownPolicy::kOccupied, UnknownPolicy::kFree}) {
    // The field counts the outside as unknown: blocked exactly under kOccupied.
    const std::vector<float> d2 =
        reference_transform(grid, policy, policy == UnknownPolicy::kOccupied);
    const DistanceField field(grid, policy);
    int mismatches = 0;
    for (std::int64_t i = 0; i < grid.voxel_count(); ++i) {
      const float expected = reference_metres(d2[i], grid.resolution());
      if (std::bit_cast<std::uint32_t>(field.centre_clearance(i)) !=
          std::bit_cast<std::uint32_t>(expected)) {
        if (++mismatches <= 5) {
          ADD_FAILURE() << "voxel " << grid.index_from_linear(i).transpose() << " got "
                        << field.centre_clearance(i) << " expected " << expected;
        }
      }
    }
    EXPECT_EQ(mismatches, 0);
  }
}

// Non-cubic sizes, sizes 1 along each axis, x not a multiple of the 16-lane block, empty and
// nearly full grids.
INSTANTIATE_TEST_SUITE_P(RandomGrids, DistanceTransformReference,
                         ::testing::Values(ReferenceCase{Index3(1, 1, 1), 0.0, 0.0, 1},
                                           ReferenceCase{Index3(1, 1, 1), 1.0, 0.0, 2},
                                           ReferenceCase{Index3(1, 9, 6), 0.1, 0.05, 3},
                                           ReferenceCase{Index3(7, 1, 11), 0.1, 0.05, 4},
                                           ReferenceCase{Index3(13, 6, 1), 0.1, 0.05, 5},
                                           ReferenceCase{Index3(40, 1, 1), 0.05, 0.0, 6},
                                           ReferenceCase{Index3(1, 1, 40), 0.05, 0.0, 7},
                                           ReferenceCase{Index3(17, 5, 23), 0.02, 0.02, 8},
                                           ReferenceCase{Index3(33, 18, 9), 0.005, 0.01, 9},
                                           ReferenceCase{Index3(16, 16, 16), 0.0, 0.0, 10},
                                           ReferenceCase{Index3(20, 31, 12), 0.0005, 0.0, 11},
                                           ReferenceCase{Index3(9, 12, 14), 0.9, 0.05, 12},
                                           ReferenceCase{Index3(48, 40, 30), 0.001, 0.001, 13},
                                           // Long sparse lines: few envelope sites over long tiles,
                                           // several tiles along x.
                                           ReferenceCase{Index3(300, 12, 10), 0.001, 0.0, 14},
                                           ReferenceCase{Index3(20, 150, 30), 0.0003, 0.0, 15}));

}  // namespace
}  // namespace mavnav::map
