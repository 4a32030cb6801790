// Incremental updates of the distance field: the same exact transform, run on the boxes where
// clearances can change. Why a box transform and not a brushfire (Lau et al. 2013): propagating
// nearest obstacles between neighbours is not exact on every lattice configuration, and the
// guarantee here is bit-for-bit equality with a full rebuild (docs/map.md, "Incremental updates").
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "distance_field_internal.hpp"
#include "mavnav/core/error.hpp"
#include "mavnav/map/distance_field.hpp"

namespace mavnav::map {

void VoxelBox::extend(const VoxelBox& other) {
  if (other.empty()) return;
  if (empty()) {
    *this = other;
    return;
  }
  min = min.cwiseMin(other.min);
  max = max.cwiseMax(other.max);
}

namespace {

// Changes are grouped by bricks of this many voxels per axis when separate local transforms
// cost less than one over their common box (changes scattered over a scan's frustum).
constexpr int kUpdateBrick = 16;
// Squared distances stay below 2²² voxel² (exact in float, as every intermediate of the full
// transform then is) for clearances below 2048 voxels; from this clearance on, leave it to a
// full rebuild, whose own roundings a local transform need not reproduce.
constexpr double kExactVoxels = 2000.0;
// 3·√3/2 (the star-shape argument of affected_box), rounded up.
constexpr double kFloodSlack = 2.6;

// An upper bound, in voxels, of the true clearance behind a stored one (rounded toward zero to
// float: < 2⁻²³ relative below the truth, and the division adds one more rounding).
double voxels_at_most(float metres, double inverse_res) {
  return double(metres) * inverse_res * (1.0 + 1e-6) + 1e-6;
}

VoxelBox grown_box(const VoxelBox& box, double margin, const Index3& n) {
  // A margin beyond the grid's extent (or +inf) is the whole grid.
  const int m = margin >= double(n.maxCoeff()) ? n.maxCoeff() : static_cast<int>(margin);
  VoxelBox out;
  out.min = (box.min - Index3::Constant(m)).cwiseMax(Index3::Zero());
  out.max = (box.max + Index3::Constant(m)).cwiseMin(n - Index3::Ones());
  return out;
}

bool covers_grid(const VoxelBox& box, const Index3& n) {
  return box.min == Index3::Zero() && box.max == n - Index3::Ones();
}

// Largest value of `values` over the voxels of `box` (grid-sized layout).
template <typename Value>
float box_max(const float* values, const Index3& n, const VoxelBox& box, Value&& value_of) {
  float best = 0.0F;
  for (int z = box.min.z(); z <= box.max.z(); ++z) {
    for (int y = box.min.y(); y <= box.max.y(); ++y) {
      const std::int64_t row = (std::int64_t{z} * n.y() + y) * n.x();
      for (int x = box.min.x(); x <= box.max.x(); ++x) {
        best = std::max(best, value_of(values, row + x));
      }
    }
  }
  return best;
}

}  // namespace

VoxelBox DistanceField::changed_since(std::uint64_t generation) const {
  VoxelBox all;
  all.min = Index3::Zero();
  all.max = grid_->size() - Index3::Ones();
  if (generation == generation_) return {};
  if (generation > generation_ || generation_ - generation > kHistory) return all;
  VoxelBox out;
  for (std::uint64_t g = generation + 1; g <= generation_; ++g) {
    out.extend(history_[(g - 1) % kHistory]);
  }
  return out;
}

void DistanceField::rebuild() {
  detail::cube_distance_transform_into(*grid_, policy_, policy_ == UnknownPolicy::kOccupied, true,
                                       centre_.get());
  const double limit = kExactVoxels * grid_->resolution();
  beyond_exact_range_ = false;
  for (std::int64_t i = 0; i < count_; ++i) {
    const float c = centre_[i];
    if (c != std::numeric_limits<float>::infinity() && c >= limit) {
      beyond_exact_range_ = true;
      break;
    }
  }
  range_checked_ = true;
}

bool DistanceField::affected_box(std::span<const std::int64_t> changed, VoxelBox& affected) {
  // For a changed voxel c and a direction u, h(t) = clr(c + t·u) − t never increases (the old
  // clearance clr is 1-Lipschitz). A voxel v whose clearance changes has its nearest cube, old or
  // new, at c: clr(v) ≥ dist(v, cube c) ≥ |v − c| − √3/2, so h > −√3/2 all along the segment
  // c → v, and the voxels w nearest to its points (a 26-connected chain from c to v) keep
  // clr(w) ≥ |w − c| − 3√3/2 ≥ dist(w, box of the group) − 3√3/2. The flood from the group over
  // such voxels therefore reaches every voxel that can change.
  const VoxelGrid& grid = *grid_;
  const Index3& n = grid.size();
  const double inverse_res = 1.0 / grid.resolution();
  VoxelBox group;
  std::vector<Index3> queue;
  queue.reserve(changed.size());
  if (flood_marks_.empty()) flood_marks_.assign(static_cast<std::size_t>(count_ / 64 + 1), 0);
  const auto mark = [&](std::int64_t i) {
    flood_marks_[static_cast<std::size_t>(i >> 6)] |= std::uint64_t{1} << (i & 63);
  };
  for (const std::int64_t linear : changed) {
    const Index3 v = grid.index_from_linear(linear);
    group.extend(VoxelBox{v, v});
  }
  // Every voxel of the group's box passes the test (distance 0): the flood starts from the box's
  // surface and never enters it again.
  for (int z = group.min.z(); z <= group.max.z(); ++z) {
    for (int y = group.min.y(); y <= group.max.y(); ++y) {
      const bool face =
          z == group.min.z() || z == group.max.z() || y == group.min.y() || y == group.max.y();
      const int step = face ? 1 : std::max(1, group.max.x() - group.min.x());
      for (int x = group.min.x(); x <= group.max.x(); x += step) queue.emplace_back(x, y, z);
    }
  }
  affected = group;
  const std::size_t limit = static_cast<std::size_t>(count_ / 4);
  bool overflow = false;
  const std::int64_t stride_y = n.x();
  const std::int64_t stride_z = std::int64_t{n.x()} * n.y();
  // reach(w) = the bound of clr(w) in voxels (voxels_at_most) + the slack, as one multiply-add.
  const double scale = inverse_res * (1.0 + 1e-6);
  const double offset = 1e-6 + kFloodSlack;
  for (std::size_t head = 0; head < queue.size() && !overflow; ++head) {
    const Index3 w = queue[head];
    const std::int64_t at = grid.linear_index(w);
    // Squared distance to the group's box along each axis, for the offsets −1, 0, +1.
    double gap[3][3];
    int lo[3];
    int hi[3];
    for (int a = 0; a < 3; ++a) {
      for (int d = -1; d <= 1; ++d) {
        const int c = w[a] + d;
        const int e = std::max({group.min[a] - c, c - group.max[a], 0});
        gap[a][d + 1] = double(e) * double(e);
      }
      lo[a] = w[a] > 0 ? -1 : 0;
      hi[a] = w[a] < n[a] - 1 ? 1 : 0;
    }
    for (int dz = lo[2]; dz <= hi[2]; ++dz) {
      for (int dy = lo[1]; dy <= hi[1]; ++dy) {
        const double gap_yz = gap[1][dy + 1] + gap[2][dz + 1];
        const std::int64_t row = at + dy * stride_y + dz * stride_z;
        for (int dx = lo[0]; dx <= hi[0]; ++dx) {
          const std::int64_t linear = row + dx;
          const double gap2 = gap_yz + gap[0][dx + 1];
          if (gap2 == 0.0) continue;  // inside the group's box
          if ((flood_marks_[static_cast<std::size_t>(linear >> 6)] >> (linear & 63) & 1U) != 0) {
            continue;
          }
          const double reach = double(centre_[linear]) * scale + offset;
          if (reach * reach < gap2) continue;
          mark(linear);
          const Index3 u = w + Index3(dx, dy, dz);
          queue.push_back(u);
          affected.min = affected.min.cwiseMin(u);
          affected.max = affected.max.cwiseMax(u);
        }
      }
    }
    overflow = queue.size() > limit;
  }
  for (const Index3& v : queue) {
    const std::int64_t linear = grid.linear_index(v);
    flood_marks_[static_cast<std::size_t>(linear >> 6)] &= ~(std::uint64_t{1} << (linear & 63));
  }
  return !overflow;
}

bool DistanceField::update_locally(std::span<const std::int64_t> changed, bool inserted,
                                   FieldUpdate& report) {
  const VoxelGrid& grid = *grid_;
  const Index3& n = grid.size();
  const double inverse_res = 1.0 / grid.resolution();
  const float* const old = centre_.get();
  const auto old_voxels = [&](const float* values, std::int64_t i) {
    return static_cast<float>(voxels_at_most(values[i], inverse_res));
  };
  VoxelBox affected;
  if (!affected_box(changed, affected)) return false;

  // Insertions: the new clearance is min(old, distance to the inserted cubes), and that distance
  // is exact from a transform over the affected box with only the inserted voxels blocked (all of
  // them lie in it). Removals: the transform over the affected box grown by m2, with the grid's
  // blocked voxels there (and, under kOccupied, a blocked layer where the box meets the grid's
  // border, as the full transform's blocked outside). Obstacles beyond the grown box are at
  // least m2 + ½ voxel from every affected centre, so a result at most that is exact; otherwise
  // grow by the result (an upper bound of the truth) and transform again.
  double reach = inserted ? 0.0 : std::ceil(double(box_max(old, n, affected, old_voxels))) + 1.0;
  std::vector<float> local;
  for (;;) {
    const VoxelBox window = inserted ? affected : grown_box(affected, reach, n);
    const bool whole = inserted || covers_grid(window, n);
    if (window.voxel_count() * 2 > count_) return false;
    const bool pad = !inserted && policy_ == UnknownPolicy::kOccupied;
    Index3 low_pad = Index3::Zero();
    Index3 high_pad = Index3::Zero();
    for (int a = 0; a < 3; ++a) {
      low_pad[a] = pad && window.min[a] == 0 ? 1 : 0;
      high_pad[a] = pad && window.max[a] == n[a] - 1 ? 1 : 0;
    }
    const Index3 size = window.max - window.min + Index3::Ones() + low_pad + high_pad;
    const Index3 offset = window.min - low_pad;
    VoxelGrid sub(size, grid.resolution(),
                  grid.origin() + offset.cast<double>() * grid.resolution(),
                  inserted ? VoxelState::kFree : VoxelState::kOccupied);
    if (inserted) {
      for (const std::int64_t linear : changed) {
        sub.set_state(grid.index_from_linear(linear) - offset, VoxelState::kOccupied);
      }
    } else {
      const VoxelState* const source = grid.states().data();
      VoxelState* const target = sub.states().data();
      const int row_length = window.max.x() - window.min.x() + 1;
      for (int z = window.min.z(); z <= window.max.z(); ++z) {
        for (int y = window.min.y(); y <= window.max.y(); ++y) {
          std::memcpy(target + sub.linear_index(Index3(window.min.x(), y, z) - offset),
                      source + grid.linear_index({window.min.x(), y, z}),
                      static_cast<std::size_t>(row_length));
        }
      }
    }
    local.resize(static_cast<std::size_t>(sub.voxel_count()));
    detail::cube_distance_transform_into(sub, inserted ? UnknownPolicy::kFree : policy_, false,
                                         true, local.data());
    report.transformed_voxels += sub.voxel_count();
    ++report.boxes;
    // The new values of the affected box, in the window's layout.
    const VoxelBox inside{affected.min - offset, affected.max - offset};
    if (inserted) {
      for (int z = affected.min.z(); z <= affected.max.z(); ++z) {
        for (int y = affected.min.y(); y <= affected.max.y(); ++y) {
          float* from = local.data() + sub.linear_index(Index3(affected.min.x(), y, z) - offset);
          const float* was = old + grid.linear_index({affected.min.x(), y, z});
          for (int x = 0; x <= affected.max.x() - affected.min.x(); ++x) {
            from[x] = std::min(from[x], was[x]);
          }
        }
      }
    }
    const float highest =
        box_max(local.data(), size, inside, [&](const float* values, std::int64_t i) {
          return values[i] == std::numeric_limits<float>::infinity()
                     ? values[i]
                     : static_cast<float>(voxels_at_most(values[i], inverse_res));
        });
    if (highest != std::numeric_limits<float>::infinity() && double(highest) >= kExactVoxels) {
      return false;
    }
    if (whole || double(highest) <= reach + 0.5 - 1e-3) {
      for (int z = affected.min.z(); z <= affected.max.z(); ++z) {
        for (int y = affected.min.y(); y <= affected.max.y(); ++y) {
          const float* from =
              local.data() + sub.linear_index(Index3(affected.min.x(), y, z) - offset);
          float* to = centre_.get() + grid.linear_index({affected.min.x(), y, z});
          std::copy_n(from, affected.max.x() - affected.min.x() + 1, to);
        }
      }
      report.changed.extend(affected);
      return true;
    }
    reach = std::max(reach + 1.0, std::ceil(double(highest)) + 1.0);
  }
}

FieldUpdate DistanceField::update(VoxelGrid& grid, std::span<const VoxelChange> changes) {
  if (&grid != grid_) {
    throw Error(ErrorKind::kBadInput,
                "distance field update: the grid given is not the one the field was built on");
  }
  for (const VoxelChange& change : changes) {
    if (!grid.contains(change.voxel)) {
      throw Error(ErrorKind::kBadInput,
                  "distance field update: voxel (" + std::to_string(change.voxel.x()) + ", " +
                      std::to_string(change.voxel.y()) + ", " + std::to_string(change.voxel.z()) +
                      ") lies outside the grid");
    }
    if (static_cast<std::uint8_t>(change.state) > static_cast<std::uint8_t>(VoxelState::kUnknown)) {
      throw Error(ErrorKind::kBadInput, "distance field update: invalid voxel state " +
                                            std::to_string(static_cast<int>(change.state)));
    }
  }
  // The last change of each voxel, in voxel order.
  std::vector<std::pair<std::int64_t, std::uint32_t>> order(changes.size());
  for (std::size_t i = 0; i < changes.size(); ++i) {
    order[i] = {grid.linear_index(changes[i].voxel), static_cast<std::uint32_t>(i)};
  }
  std::sort(order.begin(), order.end());
  FieldUpdate report;
  struct Blocking {
    std::int64_t brick;
    std::int64_t linear;
    VoxelState state;
  };
  std::vector<Blocking> blocking;
  const Index3 bricks = (grid.size().array() + kUpdateBrick - 1) / kUpdateBrick;
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (i + 1 < order.size() && order[i + 1].first == order[i].first) continue;
    const std::int64_t linear = order[i].first;
    const VoxelState next = changes[order[i].second].state;
    const VoxelState now = grid.state(linear);
    if (now == next) continue;
    ++report.changed_states;
    if (VoxelGrid::blocks(now, policy_) == VoxelGrid::blocks(next, policy_)) {
      grid.set_state(linear, next);
      continue;
    }
    const Index3 v = grid.index_from_linear(linear);
    const Index3 b = v / kUpdateBrick;
    blocking.push_back(
        {(std::int64_t{b.z()} * bricks.y() + b.y()) * bricks.x() + b.x(), linear, next});
  }
  if (report.changed_states == 0) return report;
  report.changed_blocking = static_cast<std::int64_t>(blocking.size());
  ++generation_;
  if (history_.size() < kHistory) history_.resize(kHistory);
  if (!blocking.empty()) {
    if (!range_checked_) {
      // No scan needed when the geometry bounds every finite clearance below kExactVoxels: under
      // kOccupied by half the shortest side (the blocked outside), else by the grid's diagonal.
      const Eigen::Vector3d size = grid.size().cast<double>();
      const double bound =
          policy_ == UnknownPolicy::kOccupied ? 0.5 * size.minCoeff() + 1.0 : size.norm() + 1.0;
      range_checked_ = bound < kExactVoxels;
    }
    if (!range_checked_) {
      const double limit = kExactVoxels * grid.resolution();
      for (std::int64_t i = 0; i < count_ && !beyond_exact_range_; ++i) {
        const float c = centre_[i];
        beyond_exact_range_ = c != std::numeric_limits<float>::infinity() && c >= limit;
      }
      range_checked_ = true;
    }
    // Removals first, then insertions: each step leaves the field equal to a rebuild of the grid
    // at that point, so the end result is too.
    std::stable_sort(blocking.begin(), blocking.end(), [&](const Blocking& a, const Blocking& b) {
      const bool a_in = VoxelGrid::blocks(a.state, policy_);
      const bool b_in = VoxelGrid::blocks(b.state, policy_);
      return a_in != b_in ? b_in : a.brick < b.brick;
    });
    // Groups: the changes of one kind in 26-connected clusters of the bricks they fall in, so
    // that separate objects get separate (small) transforms and one contiguous region (a scan's
    // newly seen free space) one transform.
    std::vector<std::size_t> group_end;
    for (std::size_t kind_begin = 0; kind_begin < blocking.size();) {
      const bool inserted = VoxelGrid::blocks(blocking[kind_begin].state, policy_);
      std::size_t kind_end = kind_begin;
      while (kind_end < blocking.size() &&
             VoxelGrid::blocks(blocking[kind_end].state, policy_) == inserted) {
        ++kind_end;
      }
      std::vector<std::int64_t> used;  // the bricks, sorted (blocking is sorted by brick)
      for (std::size_t i = kind_begin; i < kind_end; ++i) {
        if (used.empty() || used.back() != blocking[i].brick) used.push_back(blocking[i].brick);
      }
      std::vector<std::size_t> parent(used.size());
      for (std::size_t i = 0; i < used.size(); ++i) parent[i] = i;
      const auto root = [&](std::size_t i) {
        while (parent[i] != i) i = parent[i] = parent[parent[i]];
        return i;
      };
      for (std::size_t i = 0; i < used.size(); ++i) {
        const std::int64_t id = used[i];
        const Index3 b(static_cast<int>(id % bricks.x()),
                       static_cast<int>(id / bricks.x() % bricks.y()),
                       static_cast<int>(id / (std::int64_t{bricks.x()} * bricks.y())));
        for (int dz = -1; dz <= 1; ++dz) {
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
              const Index3 c = b + Index3(dx, dy, dz);
              if ((c.array() < 0).any() || (c.array() >= bricks.array()).any()) continue;
              const std::int64_t other =
                  (std::int64_t{c.z()} * bricks.y() + c.y()) * bricks.x() + c.x();
              if (other >= id) continue;  // each pair once
              const auto at = std::lower_bound(used.begin(), used.end(), other);
              if (at == used.end() || *at != other) continue;
              const std::size_t a = root(i);
              const std::size_t r = root(static_cast<std::size_t>(at - used.begin()));
              parent[std::max(a, r)] = std::min(a, r);
            }
          }
        }
      }
      // Cluster of each change: the smallest brick index of its cluster.
      std::vector<std::pair<std::size_t, std::size_t>> cluster;  // (cluster, position)
      std::size_t u = 0;
      for (std::size_t i = kind_begin; i < kind_end; ++i) {
        while (used[u] != blocking[i].brick) ++u;
        cluster.emplace_back(root(u), i);
      }
      std::stable_sort(cluster.begin(), cluster.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      std::vector<Blocking> ordered;
      ordered.reserve(cluster.size());
      for (std::size_t i = 0; i < cluster.size(); ++i) {
        ordered.push_back(blocking[cluster[i].second]);
        if (i + 1 == cluster.size() || cluster[i + 1].first != cluster[i].first) {
          group_end.push_back(kind_begin + i + 1);
        }
      }
      std::copy(ordered.begin(), ordered.end(),
                blocking.begin() + static_cast<std::ptrdiff_t>(kind_begin));
      kind_begin = kind_end;
    }
    std::vector<std::int64_t> group;
    std::size_t begin = 0;
    bool full = beyond_exact_range_;
    for (std::size_t g = 0; g < group_end.size() && !full; ++g) {
      group.clear();
      for (std::size_t i = begin; i < group_end[g]; ++i) {
        grid.set_state(blocking[i].linear, blocking[i].state);
        group.push_back(blocking[i].linear);
      }
      const bool inserted = VoxelGrid::blocks(blocking[begin].state, policy_);
      begin = group_end[g];
      full = !update_locally(group, inserted, report);
    }
    if (full) {
      for (std::size_t i = begin; i < blocking.size(); ++i) {
        grid.set_state(blocking[i].linear, blocking[i].state);
      }
      rebuild();
      report.full_rebuild = true;
      report.transformed_voxels += count_;
      report.changed = VoxelBox{Index3::Zero(), grid.size() - Index3::Ones()};
    }
  }
  history_[(generation_ - 1) % kHistory] = report.changed;
  return report;
}

}  // namespace mavnav::map
