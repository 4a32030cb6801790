#include "bit_layouts.hpp"

#include <algorithm>
#include <cstddef>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#define MAVNAV_BIT_LAYOUTS_SSE2 1
#endif

namespace mavnav::plan::detail {
namespace {

// 64 bits of `words` starting at bit position p (p ≥ 0; reads words p >> 6 and the next one).
inline std::uint64_t bit_layouts_load(const std::uint64_t* words, std::int64_t p) {
  const std::uint64_t* w = words + (p >> 6);
  const unsigned s = static_cast<unsigned>(p & 63);
  // (w[1] << 1) << (63 − s) is w[1] << (64 − s) for s > 0 and 0 for s = 0, without a branch.
  return (w[0] >> s) | ((w[1] << 1) << (63 - s));
}

// ORs the 64 bits of v into `words` at bit position p (touches word p >> 6 and the next one).
inline void bit_layouts_or_store(std::uint64_t* words, std::int64_t p, std::uint64_t v) {
  std::uint64_t* w = words + (p >> 6);
  const unsigned s = static_cast<unsigned>(p & 63);
  w[0] |= v << s;
  w[1] |= (v >> 1) >> (63 - s);
}

// 64 bytes -> 64 bits, bit i set when b[i] != 0.
inline std::uint64_t bit_layouts_pack64(const std::uint8_t* b) {
#if defined(MAVNAV_BIT_LAYOUTS_SSE2)
  const __m128i zero = _mm_setzero_si128();
  std::uint64_t m = 0;
  for (int i = 0; i < 4; ++i) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b + 16 * i));
    const auto blocked = static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, zero)));
    m |= std::uint64_t{~blocked & 0xFFFFu} << (16 * i);
  }
  return m;
#else
  std::uint64_t m = 0;
  for (int i = 0; i < 64; ++i) m |= std::uint64_t{b[i] != 0} << i;
  return m;
#endif
}

// One round of the 64×64 transpose: swaps the j×j blocks above and below the diagonal of every
// 2j×2j diagonal block (element (k, c + j) with (k + j, c), k and c having bit j clear). With j a
// constant the inner loop runs over j consecutive rows, which the compiler unrolls and vectorises.
template <int J>
inline void bit_layouts_transpose_round(std::uint64_t* a) {
  constexpr std::uint64_t kMask = [] {
    std::uint64_t m = 0;
    for (int c = 0; c < 64; ++c) m |= std::uint64_t{(c & J) == 0} << c;
    return m;
  }();
  for (int k0 = 0; k0 < 64; k0 += 2 * J) {
    for (int k = k0; k < k0 + J; ++k) {
      const std::uint64_t t = ((a[k] >> J) ^ a[k + J]) & kMask;
      a[k] ^= t << J;
      a[k + J] ^= t;
    }
  }
}

// In-place transpose of a 64×64 bit matrix, row r = a[r], column c = bit c: afterwards bit r of
// a[c] is the former bit c of a[r]. Six rounds of block swaps (32×32, 16×16, ..., 1×1).
inline void bit_layouts_transpose64(std::uint64_t* a) {
  bit_layouts_transpose_round<32>(a);
  bit_layouts_transpose_round<16>(a);
  bit_layouts_transpose_round<8>(a);
  bit_layouts_transpose_round<4>(a);
  bit_layouts_transpose_round<2>(a);
  bit_layouts_transpose_round<1>(a);
}

// One transposed layout from layout 0. The grid is seen as `outer` slabs of `rows` × `cols`
// bits, bit (o, r, c) at src position bias + c + r·src_row + o·src_outer and at dst position
// bias + r + c·dst_col + o·dst_outer. Blocks of 64 rows × 64 columns are gathered from src (one
// unaligned word per row, masked to the columns left), transposed, and each column ORed into dst
// as one unaligned word (rows past the end are zero, so nothing lands outside the column).
void bit_layouts_transpose_pass(const std::uint64_t* src, std::uint64_t* dst, std::int64_t bias,
                                std::int64_t outer, std::int64_t rows, std::int64_t cols,
                                std::int64_t src_row, std::int64_t src_outer, std::int64_t dst_col,
                                std::int64_t dst_outer) {
  alignas(64) std::uint64_t block[64];
  for (std::int64_t o = 0; o < outer; ++o) {
    for (std::int64_t r0 = 0; r0 < rows; r0 += 64) {
      const int nr = static_cast<int>(std::min<std::int64_t>(64, rows - r0));
      for (std::int64_t c0 = 0; c0 < cols; c0 += 64) {
        const int nc = static_cast<int>(std::min<std::int64_t>(64, cols - c0));
        // All ones for nc = 64, else the low nc bits.
        const std::uint64_t col_mask = ~std::uint64_t{0} >> (64 - nc);
        std::int64_t p = bias + c0 + r0 * src_row + o * src_outer;
        for (int r = 0; r < nr; ++r, p += src_row) block[r] = bit_layouts_load(src, p) & col_mask;
        std::fill(block + nr, block + 64, std::uint64_t{0});
        bit_layouts_transpose64(block);
        std::int64_t q = bias + r0 + c0 * dst_col + o * dst_outer;
        for (int c = 0; c < nc; ++c, q += dst_col) bit_layouts_or_store(dst, q, block[c]);
      }
    }
  }
}

}  // namespace

void pack_bit_layouts(const std::uint8_t* bytes, std::int64_t px, std::int64_t py, std::int64_t pz,
                      std::int64_t bias, std::array<std::vector<std::uint64_t>, 3>& layouts) {
  const std::int64_t count = px * py * pz;
  const auto words = static_cast<std::size_t>((bias + count + 63) / 64 + 2);
  for (std::vector<std::uint64_t>& layout : layouts) layout.assign(words, 0);

  // Layout 0: 64 bytes -> one word, stored at bit bias + i (two ORs when bias isn't a multiple
  // of 64); the last partial chunk goes through a zero-padded copy.
  std::uint64_t* l0 = layouts[0].data();
  std::int64_t i = 0;
  for (; i + 64 <= count; i += 64)
    bit_layouts_or_store(l0, bias + i, bit_layouts_pack64(bytes + i));
  if (i < count) {
    alignas(16) std::uint8_t tail[64] = {};
    std::memcpy(tail, bytes + i, static_cast<std::size_t>(count - i));
    bit_layouts_or_store(l0, bias + i, bit_layouts_pack64(tail));
  }

  // Layout 1 (y fastest): slabs z, rows y, columns x.
  bit_layouts_transpose_pass(l0, layouts[1].data(), bias, pz, py, px, px, px * py, py * pz, py);
  // Layout 2 (z fastest): slabs y, rows z, columns x.
  bit_layouts_transpose_pass(l0, layouts[2].data(), bias, py, pz, px, px * py, px, pz, pz * px);
}

}  // namespace mavnav::plan::detail
