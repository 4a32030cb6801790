// Private to src/plan: packing of the padded traversable bytes into the three bit layouts that
// JumpPointSearch's ray bitsets use (one per axis, that axis fastest).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace mavnav::plan::detail {

// Packs the padded traversable bytes (size px·py·pz, indexed x + px·y + px·py·z, non-zero =
// traversable) into three bitsets, bit p being words[p >> 6] >> (p & 63) & 1:
// - layout 0 (x fastest): bit bias + x + px·y + px·py·z
// - layout 1 (y fastest): bit bias + y + py·z + py·pz·x
// - layout 2 (z fastest): bit bias + z + pz·x + pz·px·y
// Each vector is resized to (bias + px·py·pz + 63) / 64 + 2 words and overwritten; no other bit
// is set. bias ≥ 0, px, py, pz ≥ 1. Layout 0 is packed 16 bytes at a time, layouts 1 and 2 are
// 64×64 bit-matrix transposes of layout-0 words; no allocation besides the outputs.
void pack_bit_layouts(const std::uint8_t* bytes, std::int64_t px, std::int64_t py, std::int64_t pz,
                      std::int64_t bias, std::array<std::vector<std::uint64_t>, 3>& layouts);

}  // namespace mavnav::plan::detail
