// detail::pack_bit_layouts (SSE2 packing of layout 0, 64×64 bit transposes for layouts 1 and 2)
// against a per-voxel reference written from the layout rules, word for word: random bytes of
// several densities with any non-zero value as traversable, tiny grids, every axis around the
// 64-bit block edges (63/64/65, 127/128/129), one larger grid, and a few bias values.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "../../src/plan/bit_layouts.hpp"

namespace mavnav::plan {
namespace {

using BitLayoutsWords = std::array<std::vector<std::uint64_t>, 3>;

BitLayoutsWords bit_layouts_reference(const std::vector<std::uint8_t>& bytes, std::int64_t px,
                                      std::int64_t py, std::int64_t pz, std::int64_t bias) {
  const auto words = static_cast<std::size_t>((bias + px * py * pz + 63) / 64 + 2);
  BitLayoutsWords out;
  for (auto& layout : out) layout.assign(words, 0);
  const auto set = [](std::vector<std::uint64_t>& layout, std::int64_t p) {
    layout[static_cast<std::size_t>(p >> 6)] |= std::uint64_t{1} << (p & 63);
  };
  for (std::int64_t z = 0; z < pz; ++z) {
    for (std::int64_t y = 0; y < py; ++y) {
      for (std::int64_t x = 0; x < px; ++x) {
        if (bytes[static_cast<std::size_t>(x + px * y + px * py * z)] == 0) continue;
        set(out[0], bias + x + px * y + px * py * z);
        set(out[1], bias + y + py * z + py * pz * x);
        set(out[2], bias + z + pz * x + pz * px * y);
      }
    }
  }
  return out;
}

std::vector<std::uint8_t> bit_layouts_random_bytes(std::int64_t count, double density,
                                                   std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution open(density);
  std::uniform_int_distribution<int> value(1, 255);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(count));
  for (auto& b : bytes) b = open(rng) ? static_cast<std::uint8_t>(value(rng)) : 0;
  return bytes;
}

// Runs one size at every density and bias; fails at the first mismatching word.
void bit_layouts_check(std::int64_t px, std::int64_t py, std::int64_t pz,
                       std::vector<std::int64_t> biases = {64}) {
  const std::array<double, 5> densities{0.0, 0.05, 0.5, 0.7, 1.0};
  std::uint32_t seed = static_cast<std::uint32_t>(px * 1000003 + py * 1009 + pz);
  for (const std::int64_t bias : biases) {
    for (const double density : densities) {
      const auto bytes = bit_layouts_random_bytes(px * py * pz, density, ++seed);
      const BitLayoutsWords expected = bit_layouts_reference(bytes, px, py, pz, bias);
      BitLayoutsWords got;
      for (auto& layout : got) layout.assign(7, ~std::uint64_t{0});  // overwritten, not ORed
      detail::pack_bit_layouts(bytes.data(), px, py, pz, bias, got);
      for (int a = 0; a < 3; ++a) {
        ASSERT_EQ(got[a].size(), expected[a].size()) << "layout " << a;
        for (std::size_t w = 0; w < got[a].size(); ++w) {
          ASSERT_EQ(got[a][w], expected[a][w])
              << "size " << px << "x" << py << "x" << pz << " bias " << bias << " density "
              << density << " layout " << a << " word " << w << " of " << got[a].size();
        }
      }
    }
  }
}

TEST(BitLayouts, TinyGrids) {
  for (std::int64_t z = 1; z <= 3; ++z) {
    for (std::int64_t y = 1; y <= 3; ++y) {
      for (std::int64_t x = 1; x <= 3; ++x) bit_layouts_check(x, y, z, {64, 0, 5, 63, 100});
    }
  }
}

TEST(BitLayouts, BlockEdgesOnEachAxis) {
  for (const std::int64_t s : {63, 64, 65, 127, 128, 129}) {
    bit_layouts_check(s, 3, 2);
    bit_layouts_check(2, s, 3);
    bit_layouts_check(3, 2, s);
    bit_layouts_check(s, 5, 7, {64, 1});
    bit_layouts_check(7, s, 5, {64, 1});
    bit_layouts_check(5, 7, s, {64, 1});
  }
}

TEST(BitLayouts, BlockEdgesOnAllAxes) {
  bit_layouts_check(63, 64, 65);
  bit_layouts_check(65, 63, 64);
  bit_layouts_check(64, 65, 63, {64, 17});
  bit_layouts_check(129, 127, 65);
  bit_layouts_check(1, 129, 128);
  bit_layouts_check(128, 1, 129);
}

TEST(BitLayouts, LargerGrid) {
  bit_layouts_check(200, 90, 70);
}

}  // namespace
}  // namespace mavnav::plan
