#include "mavnav/map/distance_field.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <span>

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

struct LineWorkspace {
  std::vector<int> site;           // parabola apex positions of the lower envelope
  std::vector<double> site_value;  // and their offsets f(q)
  std::vector<double> boundary;    // envelope boundaries z[k], z[k+1]
  std::vector<float> in;
  std::vector<float> out;
  std::vector<float> block;
};

// One 1D pass of the cube distance transform: out[j] = min over sites q of g(j − q) + in[q], where
// g(0) = 0 and g(n) = (|n| − ½)² otherwise (squared distance from a voxel centre to the cube n
// voxels away along this axis). For q < j the kernel is the parabola (x − q)² at x = j − ½ and for
// q > j at x = j + ½, so the envelope of parabolas is built once and read at half-integers; reading
// a site at the "wrong" half-integer only overestimates, so the minimum of the three reads is
// exact.
void transform_line(int n, bool virtual_blocked_ends, LineWorkspace& ws) {
  auto& site = ws.site;
  auto& value = ws.site_value;
  auto& z = ws.boundary;
  site.resize(static_cast<std::size_t>(n) + 2);
  value.resize(static_cast<std::size_t>(n) + 2);
  z.resize(static_cast<std::size_t>(n) + 3);
  int k = -1;
  const auto add_site = [&](int q, double fq) {
    while (k >= 0) {
      const double dq = q - site[k];
      const double s = ((fq + double(q) * q) - (value[k] + double(site[k]) * site[k])) / (2.0 * dq);
      if (s > z[k]) {
        ++k;
        site[k] = q;
        value[k] = fq;
        z[k] = s;
        z[k + 1] = std::numeric_limits<double>::infinity();
        return;
      }
      --k;
    }
    k = 0;
    site[0] = q;
    value[0] = fq;
    z[0] = -std::numeric_limits<double>::infinity();
    z[1] = std::numeric_limits<double>::infinity();
  };
  if (virtual_blocked_ends) add_site(-1, 0.0);
  for (int q = 0; q < n; ++q) {
    if (ws.in[q] != kInf) add_site(q, ws.in[q]);
  }
  if (virtual_blocked_ends) add_site(n, 0.0);
  if (k < 0) {
    std::copy_n(ws.in.begin(), n, ws.out.begin());
    return;
  }
  int e = 0;
  double previous = 0.0;  // envelope at x = j − ½
  for (int m = 0; m <= n; ++m) {
    const double x = m - 0.5;
    while (z[e + 1] < x) ++e;
    const double dx = x - site[e];
    const double env = dx * dx + value[e];
    if (m > 0) {
      const int j = m - 1;
      ws.out[j] = static_cast<float>(std::min({double(ws.in[j]), previous, env}));
    }
    previous = env;
  }
}

}  // namespace

namespace {

// First pass, along x: the distance to the nearest blocked voxel of the row, by two sweeps.
void row_pass(const VoxelState* row, int n, UnknownPolicy policy, bool blocked_outside,
              float* out) {
  constexpr int kNone = std::numeric_limits<int>::max() / 4;
  int last = blocked_outside ? -1 : -kNone;
  for (int j = 0; j < n; ++j) {
    if (VoxelGrid::blocks(row[j], policy)) last = j;
    const int d = j - last;
    out[j] = d == 0 ? 0.0F : (d >= kNone / 2 ? kInf : (d - 0.5F) * (d - 0.5F));
  }
  last = blocked_outside ? n : n + kNone;
  for (int j = n - 1; j >= 0; --j) {
    if (out[j] == 0.0F) {
      last = j;
      continue;
    }
    const int d = last - j;
    if (d < kNone / 2) out[j] = std::min(out[j], (d - 0.5F) * (d - 0.5F));
  }
}

// Lines along y or z are strided in memory: they are processed kBlock neighbouring lines
// (consecutive x) at a time, so every gather and scatter touches whole cache lines.
constexpr int kBlock = 16;

// Fills `d2` (one float per voxel) with squared cube distances in voxel units, or, with
// `metres`, with the clearance in metres rounded toward zero.
void cube_distance_transform(const VoxelGrid& grid, UnknownPolicy policy, bool blocked_outside,
                             bool metres, float* d2) {
  const Index3& n = grid.size();
  const double res = grid.resolution();
  const VoxelState* states = grid.states().data();
  const std::int64_t rows = std::int64_t{n.y()} * n.z();
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, rows, 256), [&](const auto& range) {
    for (std::int64_t r = range.begin(); r != range.end(); ++r) {
      row_pass(states + r * n.x(), n.x(), policy, blocked_outside, d2 + r * n.x());
    }
  });
  tbb::enumerable_thread_specific<LineWorkspace> workspaces([&] {
    LineWorkspace ws;
    const int longest = n.maxCoeff();
    ws.in.resize(longest);
    ws.out.resize(longest);
    ws.block.resize(static_cast<std::size_t>(longest) * kBlock);
    return ws;
  });
  const std::int64_t plane = std::int64_t{n.x()} * n.y();
  // Pass along axis 1 (y) or 2 (z); lines are independent, so the result does not depend on how
  // TBB splits them.
  const auto pass = [&](int axis) {
    const std::int64_t step = axis == 1 ? n.x() : plane;
    const int len = n[axis];
    const int other = axis == 1 ? n.z() : n.y();
    const std::int64_t other_stride = axis == 1 ? plane : n.x();
    const int x_blocks = (n.x() + kBlock - 1) / kBlock;
    const std::int64_t tasks = std::int64_t{x_blocks} * other;
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, tasks, 8), [&](const auto& range) {
      LineWorkspace& ws = workspaces.local();
      for (std::int64_t task = range.begin(); task != range.end(); ++task) {
        const int x0 = static_cast<int>(task % x_blocks) * kBlock;
        const int width = std::min(kBlock, n.x() - x0);
        const std::int64_t base = x0 + (task / x_blocks) * other_stride;
        for (int q = 0; q < len; ++q) {
          const float* src = d2 + base + q * step;
          for (int b = 0; b < width; ++b) ws.block[b * len + q] = src[b];
        }
        for (int b = 0; b < width; ++b) {
          std::copy_n(ws.block.begin() + b * len, len, ws.in.begin());
          transform_line(len, blocked_outside, ws);
          std::copy_n(ws.out.begin(), len, ws.block.begin() + b * len);
        }
        if (metres && axis == 2) {
          for (float& v : std::span(ws.block.data(), std::size_t(width) * len)) {
            if (v == kInf) continue;
            const double d = std::sqrt(double(v)) * res;
            auto f = static_cast<float>(d);
            // Round toward zero so no stored clearance exceeds the true one.
            if (double(f) > d) f = std::nextafter(f, 0.0F);
            v = f;
          }
        }
        for (int q = 0; q < len; ++q) {
          float* dst = d2 + base + q * step;
          for (int b = 0; b < width; ++b) dst[b] = ws.block[b * len + q];
        }
      }
    });
  };
  pass(1);
  pass(2);
}

}  // namespace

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
