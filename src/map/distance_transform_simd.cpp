#include "distance_transform_simd.hpp"

#include <array>
#include <atomic>
#include <limits>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define MAVNAV_EDT_AVX512 1
#include <immintrin.h>
#endif

namespace mavnav::map::detail {
namespace {
std::atomic<bool> forced_portable{false};
}  // namespace

bool avx512_transform_supported() {
#ifdef MAVNAV_EDT_AVX512
  // __builtin_cpu_supports also checks that the OS saves the AVX-512 register state.
  static const bool supported =
      __builtin_cpu_supports("avx512f") != 0 && __builtin_cpu_supports("avx512vl") != 0;
  return supported;
#else
  return false;
#endif
}

bool avx512_transform_active() {
  return avx512_transform_supported() && !forced_portable.load(std::memory_order_relaxed);
}

void force_portable_transform(bool force) {
  forced_portable.store(force, std::memory_order_relaxed);
}

#ifdef MAVNAV_EDT_AVX512
namespace {

#define MAVNAV_AVX512 __attribute__((target("avx512f,avx512vl")))
// The helpers must inline, so that the lanes' state stays in registers.
#define MAVNAV_AVX512_INLINE inline __attribute__((target("avx512f,avx512vl"), always_inline))
// The zero-masked conversions and square root below are the plain ones: g++ 12's unmasked forms
// start from an "undefined" register that -Wmaybe-uninitialized flags.

// The lockstep kernel runs the portable transform_line (distance_field.cpp) on eight lines at
// once, one double lane per line, with the same operations on the same values, so every result is
// bit-identical. Per lane the envelope is a stack of sites (2q, h = f(q) + q²) in memory, slot
// p of lane b at [8p + b] (gathers and scatters by p); slot p holds envelope site k = p − 1. Below
// site 0 sits a sentinel (2q = −2⁴⁰, h = +inf), kept in registers only: the boundary to it is
// rise = h₀ − inf = −inf over a finite positive run, which every pop test passes, so site 0 is
// never popped, as with the portable −inf/0 sentinel.
//
// The top three entries also live in registers, and the reads keep two entries ahead: a pop (or
// an advance) then tests against registers while the gather refilling the deepest one runs in
// the background; gathers only stall the rare second pop (advance) in a row. Gathers and scatters
// were the kernel's main cost, so an entry is one 64-bit key, not two doubles: the bits of h with
// q + 1 in the 16 low bits of its significand (see encode_entry).
//
// Exactness (as in the portable code): for axes up to n = kAvx512MaxLine = 2¹⁵ voxels,
// f ≤ 2·(n + 1)², h ≤ 3·(n + 1)² < 2³², runs ≤ 2n + 2 < 2¹⁷, x ≤ n + ½; every rise, run, product
// and read is a quarter-integer below 2⁵⁰ in magnitude, so every double operation here is exact
// and a contracted multiply-add would give the same value. Only the float conversions round, as
// in the portable code. The sentinel's run 2q + 2⁴⁰ is exact too, and only ever meets −inf.
constexpr double kSentinelSite = -1099511627776.0;  // −2⁴⁰

struct alignas(64) LaneStack {
  __m512d top_site, top_height;        // envelope site k
  __m512d second_site, second_height;  // site k − 1 (the sentinel when k = 0)
  __m512d third_site, third_height;    // site k − 2 (the sentinel when k ≤ 1)
  __m256i slot;                        // p = k + 1 per lane; 0 while the lane has no site
};

// h is 0 or a quarter-integer below 2³², whose significand ends in at least 19 zero bits: the
// low 16 carry v = q + 1 ∈ [0, 2¹⁵ + 1] (q = −1 is the blocked virtual voxel). The end entry
// above the last site is +inf with v = 0 (h = +inf, 2q = −2: any finite run keeps its boundary
// at +inf).
MAVNAV_AVX512_INLINE __m512i encode_entry(__m512d height, double q) {
  return _mm512_or_si512(_mm512_castpd_si512(height),
                         _mm512_set1_epi64(static_cast<std::int64_t>(q) + 1));
}

MAVNAV_AVX512_INLINE void decode_entry(__m512i key, __m512d& site, __m512d& height) {
  const __m512i low = _mm512_set1_epi64(0xFFFF);
  height = _mm512_castsi512_pd(_mm512_and_si512(key, _mm512_set1_epi64(~std::int64_t{0xFFFF})));
  // v as a double without AVX-512 DQ: the bits of 2⁵² + v, minus 2⁵² (exact).
  const __m512d two52 = _mm512_set1_pd(0x1p52);
  const __m512d v = _mm512_sub_pd(
      _mm512_castsi512_pd(_mm512_or_si512(_mm512_and_si512(key, low), _mm512_castpd_si512(two52))),
      two52);
  site = _mm512_sub_pd(_mm512_add_pd(v, v), _mm512_set1_pd(2.0));
}

MAVNAV_AVX512_INLINE __m256i slot_index(__m256i slot) {
  return _mm256_add_epi32(_mm256_slli_epi32(slot, 3), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
}

// The lanes of `candidates` where the portable pop test holds:
// !(rise · run[k] > rise[k] · run), run[k] = 2q_k − 2q_{k−1}, rise[k] = h_k − h_{k−1}.
MAVNAV_AVX512_INLINE __mmask8 must_pop(const LaneStack& st, __mmask8 candidates, __m512d rise,
                                       __m512d run) {
  const __mmask8 beyond = _mm512_mask_cmp_pd_mask(
      candidates, _mm512_mul_pd(rise, _mm512_sub_pd(st.top_site, st.second_site)),
      _mm512_mul_pd(_mm512_sub_pd(st.top_height, st.second_height), run), _CMP_GT_OQ);
  return static_cast<__mmask8>(candidates & ~beyond);
}

// portable add_site for the lanes in `adding` (all at the same q): pop while the new parabola's
// intersection with the top site is not beyond the top's boundary, then push. Lanes in `empty`
// have no site yet and just push (their top is the sentinel, so it becomes the second entry).
MAVNAV_AVX512_INLINE void add_sites(LaneStack& st, __m512d f, double q, __mmask8 adding,
                                    __mmask8 empty, std::int64_t* stack) {
  const __m512d twice_q = _mm512_set1_pd(2.0 * q);
  const __m512d height = _mm512_add_pd(f, _mm512_set1_pd(q * q));
  __m512d rise = _mm512_sub_pd(height, st.top_height);
  __m512d run = _mm512_sub_pd(twice_q, st.top_site);
  __mmask8 pop = must_pop(st, static_cast<__mmask8>(adding & ~empty), rise, run);
  const __m256i one = _mm256_set1_epi32(1);
  const __m256i two = _mm256_set1_epi32(2);
  while (pop != 0) {
    st.slot = _mm256_mask_sub_epi32(st.slot, pop, st.slot, one);
    st.top_site = _mm512_mask_mov_pd(st.top_site, pop, st.second_site);
    st.top_height = _mm512_mask_mov_pd(st.top_height, pop, st.second_height);
    st.second_site = _mm512_mask_mov_pd(st.second_site, pop, st.third_site);
    st.second_height = _mm512_mask_mov_pd(st.second_height, pop, st.third_height);
    // Slot p − 2, or the sentinel for p ≤ 2.
    const __m256i deeper = _mm256_sub_epi32(st.slot, two);
    const __m512i key = _mm512_mask_i32gather_epi64(
        _mm512_setzero_si512(), pop, slot_index(_mm256_max_epi32(deeper, one)), stack, 8);
    __m512d deeper_site;
    __m512d deeper_height;
    decode_entry(key, deeper_site, deeper_height);
    const auto bottom = static_cast<__mmask8>(pop & _mm256_cmplt_epi32_mask(deeper, one));
    st.third_site = _mm512_mask_mov_pd(st.third_site, pop, deeper_site);
    st.third_height = _mm512_mask_mov_pd(st.third_height, pop, deeper_height);
    st.third_site = _mm512_mask_mov_pd(st.third_site, bottom, _mm512_set1_pd(kSentinelSite));
    st.third_height = _mm512_mask_mov_pd(st.third_height, bottom,
                                         _mm512_set1_pd(std::numeric_limits<double>::infinity()));
    rise = _mm512_mask_sub_pd(rise, pop, height, st.top_height);
    run = _mm512_mask_sub_pd(run, pop, twice_q, st.top_site);
    pop = must_pop(st, pop, rise, run);
  }
  st.third_site = _mm512_mask_mov_pd(st.third_site, adding, st.second_site);
  st.third_height = _mm512_mask_mov_pd(st.third_height, adding, st.second_height);
  st.second_site = _mm512_mask_mov_pd(st.second_site, adding, st.top_site);
  st.second_height = _mm512_mask_mov_pd(st.second_height, adding, st.top_height);
  st.top_site = _mm512_mask_mov_pd(st.top_site, adding, twice_q);
  st.top_height = _mm512_mask_mov_pd(st.top_height, adding, height);
  st.slot = _mm256_mask_add_epi32(st.slot, adding, st.slot, one);
  _mm512_mask_i32scatter_epi64(stack, adding, slot_index(st.slot), encode_entry(height, q), 8);
}

// sqrt(d2)·res rounded toward zero to float (portable metres_toward_zero, +inf stays +inf).
MAVNAV_AVX512_INLINE __m256 metres_toward_zero(__m256 d2, __m512d res) {
  const __m512d d = _mm512_mul_pd(_mm512_maskz_sqrt_pd(0xFF, _mm512_maskz_cvtps_pd(0xFF, d2)), res);
  const __m256 f = _mm512_maskz_cvtpd_ps(0xFF, d);
  const __mmask8 above = _mm512_cmp_pd_mask(_mm512_maskz_cvtps_pd(0xFF, f), d, _CMP_GT_OQ);
  return _mm256_castsi256_ps(_mm256_mask_sub_epi32(_mm256_castps_si256(f), above,
                                                   _mm256_castps_si256(f), _mm256_set1_epi32(1)));
}

// Eight lines of a block (the lanes in `valid`) and their envelopes.
struct Half {
  LaneStack st;
  // Read state: the envelope site e (slot e + 1) and the two slots after it.
  __m512d site, height, next_site, next_height, after_site, after_height;
  __m256i slot;
  __m256 previous;
  float* base;
  std::int64_t* stack;
  __mmask8 valid;
  __mmask8 empty;  // lanes with no site yet
  __mmask8 live;   // lanes with at least one site once the envelope is built
};

MAVNAV_AVX512_INLINE void start_envelope(Half& hf, bool virtual_blocked_ends) {
  const __m512d inf = _mm512_set1_pd(std::numeric_limits<double>::infinity());
  const __m512d sentinel_site = _mm512_set1_pd(kSentinelSite);
  hf.st.second_site = sentinel_site;
  hf.st.second_height = inf;
  hf.st.third_site = sentinel_site;
  hf.st.third_height = inf;
  hf.empty = hf.valid;
  if (virtual_blocked_ends) {
    // The blocked virtual voxel at −1: 2q = −2, h = 0 + 1.
    hf.st.top_site = _mm512_set1_pd(-2.0);
    hf.st.top_height = _mm512_set1_pd(1.0);
    _mm512_storeu_si512(hf.stack + 8, encode_entry(hf.st.top_height, -1.0));
    hf.st.slot = _mm256_set1_epi32(1);
    hf.empty = 0;
  } else {
    hf.st.top_site = sentinel_site;
    hf.st.top_height = inf;
    hf.st.slot = _mm256_setzero_si256();
  }
}

MAVNAV_AVX512_INLINE void add_sample(Half& hf, const float* sample, int q) {
  const __m512d f = _mm512_maskz_cvtps_pd(0xFF, _mm256_maskz_loadu_ps(hf.valid, sample));
  const auto adding = static_cast<__mmask8>(
      hf.valid &
      _mm512_cmp_pd_mask(f, _mm512_set1_pd(std::numeric_limits<double>::infinity()), _CMP_NEQ_OQ));
  if (adding == 0) return;
  add_sites(hf.st, f, double(q), adding, hf.empty, hf.stack);
  hf.empty = static_cast<__mmask8>(hf.empty & ~adding);
}

// Closes the envelope and prepares the reads; false when no lane has a site (all stay +inf).
MAVNAV_AVX512_INLINE bool finish_envelope(Half& hf, bool virtual_blocked_ends, int len) {
  if (virtual_blocked_ends) {
    add_sites(hf.st, _mm512_setzero_pd(), double(len), hf.valid, 0, hf.stack);
  }
  hf.live = static_cast<__mmask8>(hf.valid & ~hf.empty);
  if (hf.live == 0) return false;
  // Above the last site: the boundary +inf, never crossed.
  const __m256i end = slot_index(_mm256_add_epi32(hf.st.slot, _mm256_set1_epi32(1)));
  _mm512_mask_i32scatter_epi64(
      hf.stack, hf.live, end,
      _mm512_castpd_si512(_mm512_set1_pd(std::numeric_limits<double>::infinity())), 8);
  hf.slot = _mm256_set1_epi32(1);
  decode_entry(_mm512_maskz_loadu_epi64(hf.live, hf.stack + 8), hf.site, hf.height);
  decode_entry(_mm512_maskz_loadu_epi64(hf.live, hf.stack + 16), hf.next_site, hf.next_height);
  // Slot 3 may lie past the end entry (then it is never read: the reads never pass the end).
  decode_entry(_mm512_maskz_loadu_epi64(hf.live, hf.stack + 24), hf.after_site, hf.after_height);
  hf.previous = _mm256_setzero_ps();
  return true;
}

// The envelope at x = m − ½ (portable: advance while z[e + 1] = rise / run < x, compared as
// rise < x · run), then, for m ≥ 1, voxel m − 1.
MAVNAV_AVX512_INLINE void read_envelope(Half& hf, int m, double x, std::int64_t step,
                                        bool to_metres, __m512d res) {
  const __m512d xv = _mm512_set1_pd(x);
  const __m256i one = _mm256_set1_epi32(1);
  auto advance =
      _mm512_mask_cmp_pd_mask(hf.live, _mm512_sub_pd(hf.next_height, hf.height),
                              _mm512_mul_pd(xv, _mm512_sub_pd(hf.next_site, hf.site)), _CMP_LT_OQ);
  const __m256i two = _mm256_set1_epi32(2);
  while (advance != 0) {
    hf.slot = _mm256_mask_add_epi32(hf.slot, advance, hf.slot, one);
    hf.site = _mm512_mask_mov_pd(hf.site, advance, hf.next_site);
    hf.height = _mm512_mask_mov_pd(hf.height, advance, hf.next_height);
    hf.next_site = _mm512_mask_mov_pd(hf.next_site, advance, hf.after_site);
    hf.next_height = _mm512_mask_mov_pd(hf.next_height, advance, hf.after_height);
    const __m256i at = slot_index(_mm256_add_epi32(hf.slot, two));
    __m512d site;
    __m512d height;
    decode_entry(_mm512_mask_i32gather_epi64(_mm512_setzero_si512(), advance, at, hf.stack, 8),
                 site, height);
    hf.after_site = _mm512_mask_mov_pd(hf.after_site, advance, site);
    hf.after_height = _mm512_mask_mov_pd(hf.after_height, advance, height);
    advance = _mm512_mask_cmp_pd_mask(advance, _mm512_sub_pd(hf.next_height, hf.height),
                                      _mm512_mul_pd(xv, _mm512_sub_pd(hf.next_site, hf.site)),
                                      _CMP_LT_OQ);
  }
  const __m256 env = _mm512_maskz_cvtpd_ps(
      0xFF, _mm512_add_pd(_mm512_mul_pd(xv, _mm512_sub_pd(xv, hf.site)), hf.height));
  if (m > 0) {
    float* const out = hf.base + (m - 1) * step;
    __m256 value =
        _mm256_min_ps(_mm256_maskz_loadu_ps(hf.live, out), _mm256_min_ps(hf.previous, env));
    if (to_metres) value = metres_toward_zero(value, res);
    _mm256_mask_storeu_ps(out, hf.live, value);
  }
  hf.previous = env;
}

// The two halves of a block run interleaved: their dependency chains (gathers after pops and
// envelope advances) are independent, so the core overlaps them. The state is copied into locals
// (no address taken) so that it lives in registers.
MAVNAV_AVX512 void transform_lanes(const Half& first, const Half& second, bool two,
                                   std::int64_t step, int len, bool virtual_blocked_ends,
                                   bool to_metres, double res) {
  Half a = first;
  Half b = second;
  start_envelope(a, virtual_blocked_ends);
  if (two) start_envelope(b, virtual_blocked_ends);
  // The z pass's samples are a plane apart, beyond the hardware prefetchers' reach, and the
  // loads missing the cache were a third of the kernel: fetch kAhead samples ahead (each row
  // of the block is 64 bytes, on one or two cache lines).
  constexpr int kAhead = 16;
  const float* ahead = a.base + std::int64_t{kAhead} * step;
  for (int q = 0; q < len; ++q) {
    if (q + kAhead < len) {
      _mm_prefetch(reinterpret_cast<const char*>(ahead), _MM_HINT_T0);
      _mm_prefetch(reinterpret_cast<const char*>(ahead + 15), _MM_HINT_T0);
      ahead += step;
    }
    add_sample(a, a.base + q * step, q);
    if (two) add_sample(b, b.base + q * step, q);
  }
  const bool read_a = finish_envelope(a, virtual_blocked_ends, len);
  const bool read_b = two && finish_envelope(b, virtual_blocked_ends, len);
  const __m512d res_v = _mm512_set1_pd(res);
  double x = -0.5;
  for (int m = 0; m <= len; ++m, x += 1.0) {
    if (read_a) read_envelope(a, m, x, step, to_metres, res_v);
    if (read_b) read_envelope(b, m, x, step, to_metres, res_v);
  }
}

}  // namespace

void transform_block_avx512(float* base, std::int64_t step, int len, int width,
                            bool virtual_blocked_ends, bool to_metres, double res,
                            std::int64_t* stack) {
  const auto lanes = [](int count) {
    return static_cast<__mmask8>(count >= 8 ? 0xFFU : count <= 0 ? 0U : (1U << count) - 1U);
  };
  const std::int64_t half_stack = avx512_stack_entries(len) / 2;
  std::array<Half, 2> half{};
  half[0].base = base;
  half[0].valid = lanes(width);
  half[0].stack = stack;
  half[1].base = base + 8;
  half[1].valid = lanes(width - 8);
  half[1].stack = stack + half_stack;
  transform_lanes(half[0], half[1], width > 8, step, len, virtual_blocked_ends, to_metres, res);
}
#else
void transform_block_avx512(float*, std::int64_t, int, int, bool, bool, double, std::int64_t*) {}
#endif

}  // namespace mavnav::map::detail
