#include "mavnav/map/distance_field.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>

#include "distance_field_internal.hpp"
#include "distance_transform_simd.hpp"

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace mavnav::map {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// Coordinates within this many voxels of a lattice plane count as on it (segments built from
// voxel centres carry rounding errors far below this).
constexpr double kLatticeTolerance = 1e-9;

// floor(x) as an int, inline (std::floor and std::round are library calls on baseline x86-64,
// and they dominated clearance()); x is clamped to ±1e9 first, far outside any grid.
inline int floor_int(double x) {
  x = std::clamp(x, -1.0e9, 1.0e9);
  const int k = static_cast<int>(x);
  return k - (x < double(k) ? 1 : 0);
}
// The integer nearest to x (ties either way) and whether x lies within kLatticeTolerance of it.
inline int nearest_int(double x, bool& on_lattice) {
  const int k = floor_int(x);
  const int r = (x - double(k)) >= 0.5 ? k + 1 : k;
  on_lattice = std::abs(x - double(r)) < kLatticeTolerance;
  return r;
}

// Lines along y or z are strided in memory: kBlock neighbouring lines (consecutive x) are copied
// into an L1-resident tile one contiguous run of kBlock floats at a time (no gathers), transformed
// there lane by lane, and copied back.
constexpr int kBlock = 16;

}  // namespace

double distance_transform_scratch_bytes(const Index3& size) {
  // PassScratch's vectors: four of doubles, kBlock + 3 of 4-byte entries, and the lane stack.
  const double longest = double(size.maxCoeff()) + 5.0;
  const double per_thread = longest * (4 * sizeof(double) + (kBlock + 3) * sizeof(float)) +
                            double(detail::avx512_stack_entries(size.maxCoeff())) * 8.0;
  const double threads = double(std::max(1, tbb::this_task_arena::max_concurrency()));
  return per_thread * threads;
}

namespace {

// Per-thread scratch of the strided passes, sized once for the longest axis so that no pass
// allocates.
struct PassScratch {
  explicit PassScratch(int longest)
      : site(static_cast<std::size_t>(longest) + 2),
        apex_height(static_cast<std::size_t>(longest) + 2),
        rise(static_cast<std::size_t>(longest) + 3),
        run(static_cast<std::size_t>(longest) + 3),
        tile(static_cast<std::size_t>(longest) * kBlock),
        row_distance(static_cast<std::size_t>(longest)),
        row_kernel(static_cast<std::size_t>(longest) + 2),
        lane_stack(static_cast<std::size_t>(detail::avx512_stack_entries(longest))) {
    row_kernel[0] = 0.0F;
    for (int d = 1; d <= longest; ++d) row_kernel[d] = (float(d) - 0.5F) * (float(d) - 0.5F);
  }
  std::vector<double> site;         // 2q of the parabola apexes q of the lower envelope
  std::vector<double> apex_height;  // f(q) + q², reused by every intersection with the site
  std::vector<double> rise;         // envelope boundaries z[k] = rise[k] / run[k], kept exact
  std::vector<double> run;
  std::vector<float> tile;        // kBlock neighbouring lines, one row of kBlock floats per q
  std::vector<int> row_distance;  // the row pass's left-to-right distances
  std::vector<float> row_kernel;  // (d − ½)² by d; the entry after the row's length is set to +inf
  std::vector<std::int64_t> lane_stack;  // the AVX-512 kernel's per-lane envelope stacks
};

// One 1D pass of the cube distance transform, in place on line[0], line[stride], …:
// out[j] = min over sites q of g(j − q) + in[q], where g(0) = 0 and g(n) = (|n| − ½)² otherwise
// (squared distance from a voxel centre to the cube n voxels away along this axis). For q < j the
// kernel is the parabola (x − q)² at x = j − ½ and for q > j at x = j + ½, so the envelope of
// parabolas is built once and read at half-integers; reading a site at the "wrong" half-integer
// only overestimates, so the minimum of the three reads is exact. All sums are of quarter-integers
// far below 2⁵³, so the double arithmetic is exact and only the float store rounds.
void transform_line(float* line, std::ptrdiff_t stride, int n, bool virtual_blocked_ends,
                    PassScratch& ws) {
  // Sites are kept as 2q (the run of an intersection is then one subtraction) and as
  // h = f(q) + q², so that (x − q)² + f(q) = x·(x − 2q) + h.
  double* const twice_site = ws.site.data();
  double* const height = ws.apex_height.data();
  double* const rise = ws.rise.data();
  double* const run = ws.run.data();
  // The envelope boundary between sites k − 1 and k is z[k] = rise[k] / run[k] with run[k] > 0, a
  // rational kept exact: the pop test and the reads compare by cross-multiplying (products stay
  // far below 2⁵³), so the transform needs no division (one per boundary for the reads was
  // measured slower). Site 0 has the sentinel boundary −inf / 0, which every pop test passes
  // (0 > −inf), so the pop loop needs no bounds check.
  rise[0] = -std::numeric_limits<double>::infinity();
  run[0] = 0.0;
  int k = -1;
  int q = 0;
  if (virtual_blocked_ends) {
    k = 0;
    twice_site[0] = -2.0;
    height[0] = 1.0;
  } else {
    while (q < n && line[q * stride] == kInf) ++q;
    if (q == n) return;  // nothing finite on the line: it stays +inf
    const double qd = q;
    k = 0;
    twice_site[0] = 2.0 * qd;
    height[0] = double(line[q * stride]) + qd * qd;
    ++q;
  }
  const auto add_site = [&](double qd, double fq) {
    const double hq = fq + qd * qd;
    const double q2 = 2.0 * qd;
    double candidate_rise = hq - height[k];
    double candidate_run = q2 - twice_site[k];
    // Pop while the new parabola's intersection with site k is not beyond z[k].
    while (!(candidate_rise * run[k] > rise[k] * candidate_run)) {
      --k;
      candidate_rise = hq - height[k];
      candidate_run = q2 - twice_site[k];
    }
    ++k;
    rise[k] = candidate_rise;
    run[k] = candidate_run;
    twice_site[k] = q2;
    height[k] = hq;
  };
  for (; q < n; ++q) {
    const float fq = line[q * stride];
    if (fq != kInf) add_site(q, fq);
  }
  if (virtual_blocked_ends) add_site(n, 0.0);
  rise[k + 1] = std::numeric_limits<double>::infinity();  // z = +inf: the last site never ends
  run[k + 1] = 1.0;
  int e = 0;
  // Envelope reads at x = m − ½: the one at m = 0 only serves voxel 0.
  while (rise[e + 1] < -0.5 * run[e + 1]) ++e;
  // Rounding to float is monotonic, so min(float(a), float(b)) = float(min(a, b)): the minimum
  // can be taken after the conversion, in float.
  float previous = static_cast<float>(-0.5 * (-0.5 - twice_site[e]) + height[e]);
  double x = 0.5;
  for (int m = 1; m <= n; ++m, x += 1.0) {
    while (rise[e + 1] < x * run[e + 1]) ++e;
    const auto env = static_cast<float>(x * (x - twice_site[e]) + height[e]);
    float& out = line[(m - 1) * stride];
    out = std::min(out, std::min(previous, env));
    previous = env;
  }
}

// First pass, along x: the distance (in voxels) to the nearest blocked voxel of the row by two
// integer sweeps, then the squared kernel from a table. `kernel` holds kernel[0] = 0,
// kernel[d] = (d − ½)² for 1 ≤ d ≤ n and kernel[n + 1] = +inf (no blocked voxel on that side);
// `left` is scratch for n ints.
// `clear_row` is the result for a row without blocked voxels (most rows of a sparse map), so
// such a row is one scan of its states and a copy.
void row_pass(const VoxelState* row, int n, UnknownPolicy policy, bool blocked_outside,
              const float* kernel, const float* clear_row, int* left, float* out) {
  // Branch-free scans that the compiler vectorises: any blocking state in the row?
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(row);
  std::uint8_t any_blocked = 0;
  if (policy == UnknownPolicy::kOccupied) {
    static_assert(static_cast<std::uint8_t>(VoxelState::kFree) == 0);
    for (int j = 0; j < n; ++j) any_blocked |= bytes[j];
  } else {
    constexpr auto kOccupiedByte = static_cast<std::uint8_t>(VoxelState::kOccupied);
    for (int j = 0; j < n; ++j) any_blocked |= static_cast<std::uint8_t>(bytes[j] == kOccupiedByte);
  }
  if (any_blocked == 0) {
    std::copy_n(clear_row, n, out);
    return;
  }
  const int none = n + 1;
  // With a blocked outside the virtual voxel at −1 is 1 away from voxel 0.
  int d = blocked_outside ? 0 : none;
  for (int j = 0; j < n; ++j) {
    d = VoxelGrid::blocks(row[j], policy) ? 0 : std::min(d + 1, none);
    left[j] = d;
  }
  d = blocked_outside ? 0 : none;
  for (int j = n - 1; j >= 0; --j) {
    d = left[j] == 0 ? 0 : std::min(d + 1, none);
    out[j] = kernel[std::min(d, left[j])];
  }
}

// sqrt(d2)·res rounded toward zero to float, so no stored clearance exceeds the true one.
float metres_toward_zero(float d2, double res) {
  const double d = std::sqrt(double(d2)) * res;
  const auto f = static_cast<float>(d);
  // f > d ≥ 0 makes f positive and finite: one ulp down is nextafter(f, 0).
  return double(f) > d ? std::bit_cast<float>(std::bit_cast<std::uint32_t>(f) - 1U) : f;
}

// Transforms the `width` (≤ kBlock) lines of `len` samples starting at `base`, consecutive lines
// 1 float apart and samples `step` floats apart. With `simd` the AVX-512 kernel runs the lines
// in lockstep straight on the strided memory (same arithmetic, no tile).
void transform_block(float* base, std::int64_t step, int len, int width, bool blocked_outside,
                     bool to_metres, double res, bool simd, PassScratch& ws) {
  if (simd) {
    detail::transform_block_avx512(base, step, len, width, blocked_outside, to_metres, res,
                                   ws.lane_stack.data());
    return;
  }
  float* const tile = ws.tile.data();
  for (int q = 0; q < len; ++q) std::copy_n(base + q * step, width, tile + q * kBlock);
  for (int b = 0; b < width; ++b) transform_line(tile + b, kBlock, len, blocked_outside, ws);
  for (int q = 0; q < len; ++q) {
    const float* const row = tile + q * kBlock;
    float* const dst = base + q * step;
    if (to_metres) {
      for (int b = 0; b < width; ++b) {
        dst[b] = row[b] == kInf ? kInf : metres_toward_zero(row[b], res);
      }
    } else {
      std::copy_n(row, width, dst);
    }
  }
}

// Fills `d2` (one float per voxel) with squared cube distances in voxel units, or, with
// `metres`, with the clearance in metres rounded toward zero. Every line is transformed by the
// same arithmetic whatever thread runs it, so the result does not depend on TBB's splitting.
void cube_distance_transform(const VoxelGrid& grid, UnknownPolicy policy, bool blocked_outside,
                             bool metres, float* d2) {
  const Index3& n = grid.size();
  const double res = grid.resolution();
  const VoxelState* states = grid.states().data();
  const std::int64_t plane = std::int64_t{n.x()} * n.y();
  const int x_blocks = (n.x() + kBlock - 1) / kBlock;
  // The x pass of a row without blocked voxels: the kernel of the distance to the nearer end
  // (the virtual blocked voxels at −1 and n.x()), or +inf with a free outside.
  std::vector<float> clear_row(static_cast<std::size_t>(n.x()), kInf);
  if (blocked_outside) {
    for (int j = 0; j < n.x(); ++j) {
      const int d = std::min(j + 1, n.x() - j);
      clear_row[j] = (float(d) - 0.5F) * (float(d) - 0.5F);
    }
  }
  // Read once, so that one build never mixes the kernels (they agree bit for bit anyway).
  const bool simd = detail::avx512_transform_active() && n.maxCoeff() <= detail::kAvx512MaxLine;
  tbb::enumerable_thread_specific<PassScratch> scratch([&] { return PassScratch(n.maxCoeff()); });
  // Passes x and y one z-slice at a time, so the y pass reads the slice while it is in cache.
  tbb::parallel_for(tbb::blocked_range<int>(0, n.z(), 1), [&](const auto& range) {
    PassScratch& ws = scratch.local();
    for (int z = range.begin(); z != range.end(); ++z) {
      float* const slice = d2 + z * plane;
      const VoxelState* const slice_states = states + z * plane;
      float* const kernel = ws.row_kernel.data();
      kernel[n.x() + 1] = kInf;
      for (int y = 0; y < n.y(); ++y) {
        row_pass(slice_states + std::int64_t{y} * n.x(), n.x(), policy, blocked_outside, kernel,
                 clear_row.data(), ws.row_distance.data(), slice + std::int64_t{y} * n.x());
      }
      for (int block = 0; block < x_blocks; ++block) {
        const int x0 = block * kBlock;
        transform_block(slice + x0, n.x(), n.y(), std::min(kBlock, n.x() - x0), blocked_outside,
                        false, res, simd, ws);
      }
    }
  });
  const std::int64_t columns = std::int64_t{x_blocks} * n.y();
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, columns, 8), [&](const auto& range) {
    PassScratch& ws = scratch.local();
    for (std::int64_t task = range.begin(); task != range.end(); ++task) {
      const int x0 = static_cast<int>(task % x_blocks) * kBlock;
      const std::int64_t y = task / x_blocks;
      transform_block(d2 + x0 + y * n.x(), plane, n.z(), std::min(kBlock, n.x() - x0),
                      blocked_outside, metres, res, simd, ws);
    }
  });
}

// Asks the kernel to back the 2 MiB-aligned interior of a fresh allocation with transparent huge
// pages before anything touches it: first-touch page faults of 4 KiB pages were a large share of
// the build. Advice only; without huge pages the field works the same.
void advise_huge_pages([[maybe_unused]] float* data, [[maybe_unused]] std::int64_t count) {
#ifdef MADV_HUGEPAGE
  constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t end = begin + static_cast<std::uintptr_t>(count) * sizeof(float);
  const std::uintptr_t lo = (begin + kHugePage - 1) & ~(kHugePage - 1);
  const std::uintptr_t hi = end & ~(kHugePage - 1);
  // The aligned start as an offset into the allocation (no integer-to-pointer cast).
  if (hi > lo) (void)madvise(reinterpret_cast<char*>(data) + (lo - begin), hi - lo, MADV_HUGEPAGE);
#endif
}

}  // namespace

void detail::cube_distance_transform_into(const VoxelGrid& grid, UnknownPolicy policy,
                                          bool blocked_outside, bool metres, float* out) {
  cube_distance_transform(grid, policy, blocked_outside, metres, out);
}

std::vector<float> squared_cube_distance_transform(const VoxelGrid& grid, UnknownPolicy policy,
                                                   bool blocked_outside) {
  std::vector<float> d2(static_cast<std::size_t>(grid.voxel_count()));
  cube_distance_transform(grid, policy, blocked_outside, false, d2.data());
  return d2;
}

DistanceField::DistanceField(const VoxelGrid& grid, UnknownPolicy policy)
    : grid_(&grid),
      policy_(policy),
      count_(grid.voxel_count()),
      centre_(std::make_unique_for_overwrite<float[]>(static_cast<std::size_t>(count_))) {
  advise_huge_pages(centre_.get(), count_);
  cube_distance_transform(grid, policy, policy == UnknownPolicy::kOccupied, true, centre_.get());
}

double DistanceField::lattice_clearance(const Index3& v) const {
  if (grid_->contains(v)) return centre_[grid_->linear_index(v)];
  if (policy_ == UnknownPolicy::kOccupied) return 0.0;
  // Under kFree every blocked cube lies inside the grid, so along each axis the distance to any of
  // them from beyond the last centre is at least the distance from that centre: clamping keeps
  // the box bound valid (see piece_bound).
  const Index3 inside = v.cwiseMax(Index3::Zero()).cwiseMin(grid_->size() - Index3::Ones());
  return centre_[grid_->linear_index(inside)];
}

double DistanceField::piece_bound(const Eigen::Vector3d& u_start, const Eigen::Vector3d& u_end,
                                  const Index3& lo, const Eigen::Vector3i& width) const {
  const double res = grid_->resolution();
  const Index3& n = grid_->size();
  // The box's corners (1, 2, 4 or 8) and their clearances; a box inside the grid (the usual case)
  // is read by strides, without the per-corner bounds checks of lattice_clearance.
  std::array<Index3, 8> corner;
  std::array<double, 8> e;
  int count = 0;
  const bool inside = lo.x() >= 0 && lo.y() >= 0 && lo.z() >= 0 && lo.x() + width.x() < n.x() &&
                      lo.y() + width.y() < n.y() && lo.z() + width.z() < n.z();
  const std::int64_t sy = n.x();
  const std::int64_t sz = std::int64_t{n.x()} * n.y();
  const std::int64_t base = inside ? grid_->linear_index(lo) : 0;
  double corner_min = std::numeric_limits<double>::infinity();
  for (int dz = 0; dz <= width.z(); ++dz) {
    for (int dy = 0; dy <= width.y(); ++dy) {
      for (int dx = 0; dx <= width.x(); ++dx) {
        Index3 c = lo + Index3(dx, dy, dz);
        double ec;
        if (inside) {
          ec = centre_[base + dx + dy * sy + dz * sz];
        } else {
          if (policy_ == UnknownPolicy::kFree) {
            c = c.cwiseMax(Index3::Zero()).cwiseMin(n - Index3::Ones());
          }
          ec = lattice_clearance(c);
        }
        corner[count] = c;
        e[count] = ec;
        ++count;
        corner_min = std::min(corner_min, ec);
      }
    }
  }
  // Bound (a) per corner: E(c) minus the farthest distance from c over the piece (the distance is
  // convex along the piece, so largest at an end). A corner can only raise the bound when E(c)
  // exceeds the best bound so far, so the square roots of the others are skipped (skipping a
  // candidate only ever lowers a maximum of valid lower bounds, so this is exact or conservative).
  double best = std::max(0.0, corner_min);
  const bool point = u_start == u_end;
  for (int i = 0; i < count; ++i) {
    const double gain = e[i] - best;
    if (!(gain > 0.0)) continue;
    const Eigen::Vector3d cd = corner[i].cast<double>();
    const double far2 = point ? (u_start - cd).squaredNorm()
                              : std::max((u_start - cd).squaredNorm(), (u_end - cd).squaredNorm());
    // Only a corner nearer than `gain` can raise the bound: no square root for the others.
    if (far2 * (res * res) >= gain * gain) continue;
    best = std::max(best, e[i] - std::sqrt(far2) * res);
  }
  return best;
}

double DistanceField::exact_clearance(const Eigen::Vector3d& p, double radius) const {
  const double bound = clearance(p);
  if (bound >= radius || !p.allFinite()) return bound;
  const double res = grid_->resolution();
  const double reach = radius + res;
  const Index3 lo = grid_->index_of(p - Eigen::Vector3d::Constant(reach));
  const Index3 hi = grid_->index_of(p + Eigen::Vector3d::Constant(reach));
  const Index3& n = grid_->size();
  double best = reach;  // nothing blocked in the box: every blocked cube is ≥ reach away
  for (int z = std::max(lo.z(), 0); z <= std::min(hi.z(), n.z() - 1); ++z) {
    for (int y = std::max(lo.y(), 0); y <= std::min(hi.y(), n.y() - 1); ++y) {
      for (int x = std::max(lo.x(), 0); x <= std::min(hi.x(), n.x() - 1); ++x) {
        const Index3 v(x, y, z);
        if (!grid_->blocked(grid_->linear_index(v), policy_)) continue;
        const Eigen::Vector3d cube_lo = grid_->origin() + v.cast<double>() * res;
        const Eigen::Vector3d gap =
            (cube_lo - p).cwiseMax(p - cube_lo - Eigen::Vector3d::Constant(res)).cwiseMax(0.0);
        best = std::min(best, gap.norm());
      }
    }
  }
  return std::max(best, bound);
}

double DistanceField::clearance(const Eigen::Vector3d& p) const {
  if (!p.allFinite()) return 0.0;
  const Eigen::Vector3d u = grid_->to_centre_coordinates(p);
  Index3 lo;
  Eigen::Vector3i width;
  for (int i = 0; i < 3; ++i) {
    bool on_lattice = false;
    const int r = nearest_int(u[i], on_lattice);
    if (on_lattice) {
      lo[i] = r;
      width[i] = 0;
    } else {
      lo[i] = floor_int(u[i]);
      width[i] = 1;
    }
  }
  const Index3& n = grid_->size();
  if (width == Eigen::Vector3i::Ones() && lo.x() >= 0 && lo.y() >= 0 && lo.z() >= 0 &&
      lo.x() + 1 < n.x() && lo.y() + 1 < n.y() && lo.z() + 1 < n.z()) {
    // The common case (a point strictly inside a lattice box of the grid, as in sphere tracing):
    // piece_bound for a point, with the squared corner distances assembled from per-axis terms.
    const double res = grid_->resolution();
    const std::int64_t sy = n.x();
    const std::int64_t sz = std::int64_t{n.x()} * n.y();
    const float* c = centre_.get() + grid_->linear_index(lo);
    const std::array<double, 8> e = {c[0],  c[1],      c[sy],      c[sy + 1],
                                     c[sz], c[sz + 1], c[sz + sy], c[sz + sy + 1]};
    double corner_min = e[0];
    for (int i = 1; i < 8; ++i) corner_min = std::min(corner_min, e[i]);
    const Eigen::Vector3d f = u - lo.cast<double>();  // in [0, 1]³
    const std::array<std::array<double, 2>, 3> axis = {
        {{f.x() * f.x(), (1.0 - f.x()) * (1.0 - f.x())},
         {f.y() * f.y(), (1.0 - f.y()) * (1.0 - f.y())},
         {f.z() * f.z(), (1.0 - f.z()) * (1.0 - f.z())}}};
    double best = std::max(0.0, corner_min);
    const double res2 = res * res;
    for (int i = 0; i < 8; ++i) {
      const double gain = e[i] - best;
      if (!(gain > 0.0)) continue;
      const double d2 = axis[0][i & 1] + axis[1][(i >> 1) & 1] + axis[2][(i >> 2) & 1];
      if (d2 * res2 >= gain * gain) continue;
      best = std::max(best, e[i] - std::sqrt(d2) * res);
    }
    return best;
  }
  return piece_bound(u, u, lo, width);
}

Eigen::Vector3d DistanceField::gradient(const Eigen::Vector3d& p) const {
  if (!p.allFinite()) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d u = grid_->to_centre_coordinates(p);
  const Index3 lo(static_cast<int>(std::floor(u.x())), static_cast<int>(std::floor(u.y())),
                  static_cast<int>(std::floor(u.z())));
  const Eigen::Vector3d f = u - lo.cast<double>();
  double e[2][2][2];
  for (int dz = 0; dz < 2; ++dz) {
    for (int dy = 0; dy < 2; ++dy) {
      for (int dx = 0; dx < 2; ++dx) {
        e[dx][dy][dz] = lattice_clearance(lo + Index3(dx, dy, dz));
        if (!std::isfinite(e[dx][dy][dz])) return Eigen::Vector3d::Zero();
      }
    }
  }
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  for (int dz = 0; dz < 2; ++dz) {
    for (int dy = 0; dy < 2; ++dy) {
      for (int dx = 0; dx < 2; ++dx) {
        const double wx = dx ? f.x() : 1.0 - f.x();
        const double wy = dy ? f.y() : 1.0 - f.y();
        const double wz = dz ? f.z() : 1.0 - f.z();
        const double v = e[dx][dy][dz];
        g.x() += (dx ? 1.0 : -1.0) * wy * wz * v;
        g.y() += (dy ? 1.0 : -1.0) * wx * wz * v;
        g.z() += (dz ? 1.0 : -1.0) * wx * wy * v;
      }
    }
  }
  return g / grid_->resolution();
}

// Visits the lattice boxes (cells between adjacent voxel centres) that segment a→b passes through,
// in order. visit(lo, width, u_start, u_end, t_end) returns 0 to go on, 1 to stop.
template <typename Visitor>
void DistanceField::walk_cells(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               Visitor&& visit) const {
  const Eigen::Vector3d ua = grid_->to_centre_coordinates(a);
  const Eigen::Vector3d ub = grid_->to_centre_coordinates(b);
  const Eigen::Vector3d d = ub - ua;
  double t = 0.0;
  // Each step crosses at least one lattice plane, so the walk ends after at most |d|₁ + 3 steps.
  while (t < 1.0) {
    const Eigen::Vector3d u = ua + t * d;
    Index3 lo;
    Eigen::Vector3i width;
    double t_next = 1.0;
    for (int i = 0; i < 3; ++i) {
      if (std::abs(d[i]) < 1e-12) {
        bool on_plane = false;
        const int r = nearest_int(u[i], on_plane);
        lo[i] = on_plane ? r : floor_int(u[i]);
        width[i] = on_plane ? 0 : 1;
      } else if (d[i] > 0) {
        lo[i] = floor_int(u[i] + kLatticeTolerance);
        width[i] = 1;
        t_next = std::min(t_next, (lo[i] + 1 - ua[i]) / d[i]);
      } else {
        lo[i] = -floor_int(-(u[i] - kLatticeTolerance)) - 1;
        width[i] = 1;
        t_next = std::min(t_next, (lo[i] - ua[i]) / d[i]);
      }
    }
    t_next = std::max(t_next, t + 1e-12);
    // A last piece shorter than the lattice tolerance is rounding (an end point a few ulps past a
    // lattice plane): it belongs to this cell. Left to the next cell, whose far corners lie outside
    // the segment's box, it proved only r − 1e-14 for moves whose box keeps exactly r.
    if ((1.0 - t_next) * d.cwiseAbs().maxCoeff() < kLatticeTolerance) t_next = 1.0;
    t_next = std::min(t_next, 1.0);
    if (visit(lo, width, u, Eigen::Vector3d(ua + t_next * d), t_next) != 0) return;
    t = t_next;
  }
}

double DistanceField::segment_min_clearance(const Eigen::Vector3d& a,
                                            const Eigen::Vector3d& b) const {
  if (!a.allFinite() || !b.allFinite()) return 0.0;
  if (a == b) return clearance(a);
  double lowest = std::numeric_limits<double>::infinity();
  walk_cells(a, b,
             [&](const Index3& lo, const Eigen::Vector3i& width, const Eigen::Vector3d& u0,
                 const Eigen::Vector3d& u1, double) {
               lowest = std::min(lowest, piece_bound(u0, u1, lo, width));
               return 0;
             });
  return lowest;
}

bool DistanceField::segment_clear(const Eigen::Vector3d& a_in, const Eigen::Vector3d& b_in,
                                  double radius) const {
  if (!a_in.allFinite() || !b_in.allFinite() || !std::isfinite(radius)) return false;
  // Walk every segment in one canonical direction, so that a→b and b→a get the same answer
  // (the conservative bounds differ slightly with the direction of the walk).
  const bool swap =
      std::lexicographical_compare(b_in.data(), b_in.data() + 3, a_in.data(), a_in.data() + 3);
  const Eigen::Vector3d& a = swap ? b_in : a_in;
  const Eigen::Vector3d& b = swap ? a_in : b_in;
  const double res = grid_->resolution();
  // Radius 0 means "never touch a blocked cube": demand a clearance above zero.
  const double r = std::max(radius, 1e-9 * res);
  const double length = (b - a).norm();
  const double clear_a = clearance(a);
  if (length == 0.0) return clear_a >= r;
  const double clear_b = clearance(b);
  // Two-sided Lipschitz bound: a point at distance t from a keeps at least
  // max(clear_a − t, clear_b − (length − t)) ≥ (clear_a + clear_b − length) / 2, so one sum
  // settles every segment whose ends are both well clear (the tolerance absorbs the rounding of
  // the sum, ≈ 1e-16 relative).
  const double slack = 1e-9 * res;
  if (clear_a + clear_b - length >= 2.0 * r + slack) return true;
  const Eigen::Vector3d dir = (b - a) / length;
  const double min_step = 0.05 * res;
  double t = 0.0;
  double clear_p = clear_a;
  while (t < length) {
    const Eigen::Vector3d p = a + t * dir;
    if (t > 0.0) clear_p = clearance(p);
    // The same bound for the rest of the segment, p → b.
    if (clear_p + clear_b - (length - t) >= 2.0 * r + slack) return true;
    const double margin = clear_p - r;
    if (margin >= min_step) {
      // Clearance is 1-Lipschitz: every point within `margin` of p keeps clearance ≥ r.
      t += margin;
      continue;
    }
    // Near an obstacle: prove the segment cell by cell until the margin opens up again.
    bool failed = false;
    double t_resume = length;
    walk_cells(p, b,
               [&](const Index3& lo, const Eigen::Vector3i& width, const Eigen::Vector3d& u0,
                   const Eigen::Vector3d& u1, double t_end) {
                 if (piece_bound(u0, u1, lo, width) < r) {
                   failed = true;
                   return 1;
                 }
                 const double reached = t + t_end * (length - t);
                 if (clearance(a + reached * dir) - r >= min_step) {
                   t_resume = reached;
                   return 1;
                 }
                 return 0;
               });
    if (failed) return false;
    t = t_resume;
  }
  return clear_b >= r;
}

}  // namespace mavnav::map
