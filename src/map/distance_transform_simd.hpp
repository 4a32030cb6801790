// Private to src/map: the AVX-512 form of the distance field's strided 1D passes (y and z), run
// eight lines in lockstep, and the run-time switch between it and the portable per-line
// transform. Both produce bit-identical results; the switch lets the tests compare them.
#pragma once

#include <cstdint>

namespace mavnav::map::detail {

// True when the CPU (and OS) support the AVX-512 F/VL instructions the lockstep kernel uses.
bool avx512_transform_supported();

// Whether the strided passes currently take the AVX-512 kernel: supported and not forced off.
bool avx512_transform_active();

// Forces the portable kernel (tests use it to compare both paths); false restores the default.
// Not meant to be flipped while a build runs on another thread.
void force_portable_transform(bool force);

// The longest line the AVX-512 kernel takes (its exactness bounds and 16-bit site field);
// longer axes use the portable kernel.
inline constexpr int kAvx512MaxLine = 1 << 15;

// 64-bit entries of scratch that transform_block_avx512 needs for lines of `len` samples.
inline std::int64_t avx512_stack_entries(int len) {
  return (std::int64_t{len} + 5) * 16;
}

// The strided 1D pass over `width` (≤ 16) neighbouring lines of `len` (≤ kAvx512MaxLine) samples
// starting at `base` (consecutive lines 1 float apart, samples `step` floats apart), in place,
// the same arithmetic as the portable transform_line + metres conversion. `stack` holds
// avx512_stack_entries(len) entries. Only call when avx512_transform_supported().
void transform_block_avx512(float* base, std::int64_t step, int len, int width,
                            bool virtual_blocked_ends, bool to_metres, double res,
                            std::int64_t* stack);

}  // namespace mavnav::map::detail
