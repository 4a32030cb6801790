// The AVX-512 lockstep kernel of the strided passes against the portable per-line kernel, bit for
// bit, on random grids (the brute-force reference test covers whichever kernel the CPU takes; this
// one ties the other to it). Widths around the 8-lane halves and 16-lane blocks, long lines
// (past the prefetch distance), deep pops (dense grids) and empty lines (free outside).
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <vector>

#include "../../src/map/distance_transform_simd.hpp"
#include "mavnav/map/distance_field.hpp"
#include "test_support.hpp"

namespace mavnav::map {
namespace {

struct KernelCase {
  Index3 size;
  double occupied;
  double unknown;
  std::uint64_t seed;
};

// Restores the default kernel however the test ends.
struct PortableGuard {
  PortableGuard() { detail::force_portable_transform(true); }
  ~PortableGuard() { detail::force_portable_transform(false); }
  PortableGuard(const PortableGuard&) = delete;
  PortableGuard& operator=(const PortableGuard&) = delete;
};

int count_mismatches(const std::vector<float>& a, const std::vector<float>& b) {
  int mismatches = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::bit_cast<std::uint32_t>(a[i]) != std::bit_cast<std::uint32_t>(b[i])) ++mismatches;
  }
  return mismatches;
}

class TransformKernels : public ::testing::TestWithParam<KernelCase> {};

TEST(TransformKernelSwitch, ForcingPortableTurnsTheSimdKernelOff) {
  {
    const PortableGuard portable;
    EXPECT_FALSE(detail::avx512_transform_active());
  }
  EXPECT_EQ(detail::avx512_transform_active(), detail::avx512_transform_supported());
}

TEST_P(TransformKernels, SimdAndPortableAreBitIdentical) {
  if (!detail::avx512_transform_supported()) {
    GTEST_SKIP() << "this CPU has no AVX-512 F/VL: only the portable kernel runs here";
  }
  const KernelCase& c = GetParam();
  const VoxelGrid grid = test::random_grid(c.size, c.occupied, c.unknown, c.seed);
  for (const UnknownPolicy policy : {UnknownPolicy::kOccupied, UnknownPolicy::kFree}) {
    for (const bool blocked_outside : {true, false}) {
      ASSERT_TRUE(detail::avx512_transform_active());
      const std::vector<float> simd =
          squared_cube_distance_transform(grid, policy, blocked_outside);
      std::vector<float> portable;
      {
        const PortableGuard guard;
        portable = squared_cube_distance_transform(grid, policy, blocked_outside);
      }
      ASSERT_EQ(simd.size(), portable.size());
      EXPECT_EQ(count_mismatches(simd, portable), 0)
          << "policy " << int(policy) << ", blocked outside " << blocked_outside;
    }
    // The metric field (the z pass converts to metres in the kernel).
    const DistanceField simd_field(grid, policy);
    const auto simd_metres = simd_field.centre_clearances();
    std::vector<float> portable_metres;
    {
      const PortableGuard guard;
      const DistanceField field(grid, policy);
      portable_metres.assign(field.centre_clearances().begin(), field.centre_clearances().end());
    }
    EXPECT_EQ(count_mismatches(std::vector<float>(simd_metres.begin(), simd_metres.end()),
                               portable_metres),
              0)
        << "metres, policy " << int(policy);
  }
}

INSTANTIATE_TEST_SUITE_P(RandomGrids, TransformKernels,
                         ::testing::Values(KernelCase{Index3(1, 1, 1), 0.0, 0.0, 11},
                                           KernelCase{Index3(1, 1, 1), 1.0, 0.0, 12},
                                           KernelCase{Index3(1, 37, 29), 0.1, 0.05, 13},
                                           KernelCase{Index3(7, 3, 41), 0.1, 0.05, 14},
                                           KernelCase{Index3(8, 40, 5), 0.02, 0.0, 15},
                                           KernelCase{Index3(9, 17, 33), 0.05, 0.02, 16},
                                           KernelCase{Index3(15, 20, 21), 0.3, 0.1, 17},
                                           KernelCase{Index3(16, 16, 16), 0.0, 0.0, 18},
                                           KernelCase{Index3(17, 26, 19), 0.6, 0.2, 19},
                                           KernelCase{Index3(33, 31, 47), 0.01, 0.0, 20},
                                           KernelCase{Index3(45, 3, 90), 0.002, 0.001, 21},
                                           KernelCase{Index3(24, 64, 64), 0.9, 0.05, 22},
                                           KernelCase{Index3(50, 50, 50), 0.018, 0.0, 23}));

}  // namespace
}  // namespace mavnav::map
