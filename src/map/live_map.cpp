#include "mavnav/map/live_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "mavnav/core/error.hpp"

namespace mavnav::map {
namespace {

// Voxels of segment a→b inside the grid, in order, the one containing b excluded (Amanatides &
// Woo). Returns false when b's voxel was not reached inside the grid.
template <typename Visit>
void live_map_walk(const VoxelGrid& grid, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   Visit&& visit) {
  const Eigen::Vector3d d = b - a;
  const double length = d.norm();
  if (!(length > 0.0)) return;
  const Eigen::Vector3d lo = grid.bounds_min();
  const Eigen::Vector3d hi = grid.bounds_max();
  double t0 = 0.0;
  double t1 = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) {
      if (a[i] < lo[i] || a[i] >= hi[i]) return;
      continue;
    }
    double ta = (lo[i] - a[i]) / d[i];
    double tb = (hi[i] - a[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 >= t1) return;
  const double res = grid.resolution();
  const Eigen::Vector3d entry = a + t0 * d;
  const Index3 last = grid.index_of(b);
  Index3 v;
  Index3 step;
  Eigen::Vector3d t_max;
  Eigen::Vector3d t_delta;
  for (int i = 0; i < 3; ++i) {
    v[i] =
        std::clamp(static_cast<int>(std::floor((entry[i] - lo[i]) / res)), 0, grid.size()[i] - 1);
    if (d[i] > 0.0) {
      step[i] = 1;
      t_max[i] = (lo[i] + (v[i] + 1) * res - a[i]) / d[i];
      t_delta[i] = res / d[i];
    } else if (d[i] < 0.0) {
      step[i] = -1;
      t_max[i] = (lo[i] + v[i] * res - a[i]) / d[i];
      t_delta[i] = -res / d[i];
    } else {
      step[i] = 0;
      t_max[i] = std::numeric_limits<double>::infinity();
      t_delta[i] = std::numeric_limits<double>::infinity();
    }
  }
  // A ray crosses at most this many voxels; the bound also guards against rounding loops.
  const int budget = grid.size().sum() + 3;
  for (int n = 0; n < budget; ++n) {
    if (v == last) return;
    visit(grid.linear_index(v));
    int i = 0;
    if (t_max[1] < t_max[i]) i = 1;
    if (t_max[2] < t_max[i]) i = 2;
    if (t_max[i] > t1) return;
    v[i] += step[i];
    if (v[i] < 0 || v[i] >= grid.size()[i]) return;
    t_max[i] += t_delta[i];
  }
}

}  // namespace

const char* to_string(ScanSkip reason) {
  switch (reason) {
    case ScanSkip::kNone:
      return "none";
    case ScanSkip::kStale:
      return "stale_timestamp";
    case ScanSkip::kFrozen:
      return "frozen";
    case ScanSkip::kBadPose:
      return "bad_pose";
    case ScanSkip::kCorrupt:
      return "corrupt_range";
  }
  return "unknown";
}

LiveMap::LiveMap(const Index3& size, double resolution, const Eigen::Vector3d& origin,
                 LiveMapOptions options)
    : grid_(size, resolution, origin, VoxelState::kUnknown), options_(options) {
  if (!(options.hit_log_odds > 0.0) || !(options.miss_log_odds < 0.0) ||
      !(options.min_log_odds < 0.0) || !(options.max_log_odds > 0.0)) {
    throw Error(ErrorKind::kBadInput, "live map: hit > 0 > miss and min < 0 < max log-odds");
  }
  const auto n = static_cast<std::size_t>(grid_.voxel_count());
  log_odds_.assign(n, 0.0f);
  stamp_.assign(n, 0);
  if (options.ground_layer_occupied && std::abs(origin.z()) < 1e-9) {
    pinned_ = static_cast<std::int64_t>(size.x()) * size.y();
    for (int y = 0; y < size.y(); ++y) {
      for (int x = 0; x < size.x(); ++x) {
        const std::int64_t i = grid_.linear_index(Index3(x, y, 0));
        grid_.set_state(i, VoxelState::kOccupied);
        log_odds_[static_cast<std::size_t>(i)] = static_cast<float>(options.max_log_odds);
        ++known_;
      }
    }
  }
}

ScanSkip LiveMap::validate(const RangeScanView& scan) const {
  if (!std::isfinite(scan.t_s) || scan.t_s <= previous_t_s_) return ScanSkip::kStale;
  if (!scan.origin.allFinite() || !scan.attitude.coeffs().allFinite() ||
      std::abs(scan.attitude.norm() - 1.0) > 1e-3) {
    return ScanSkip::kBadPose;
  }
  if (scan.ranges.size() != scan.directions.size() || !(scan.min_range_m >= 0.0) ||
      !(scan.max_range_m > scan.min_range_m)) {
    return ScanSkip::kCorrupt;
  }
  for (const float r : scan.ranges) {
    const bool ok =
        r == 0.0f || std::isinf(r) ? r >= 0.0f : (r >= scan.min_range_m && r <= scan.max_range_m);
    if (!ok) return ScanSkip::kCorrupt;  // NaN fails every comparison
  }
  if (has_previous_ && previous_ranges_.size() == scan.ranges.size() &&
      std::memcmp(previous_ranges_.data(), scan.ranges.data(),
                  scan.ranges.size() * sizeof(float)) == 0) {
    return ScanSkip::kFrozen;
  }
  return ScanSkip::kNone;
}

ScanUpdate LiveMap::integrate(const RangeScanView& scan) {
  ScanUpdate update;
  update.skipped = validate(scan);
  // A frozen camera repeats itself: compare with whatever came last, integrated or not.
  if (update.skipped != ScanSkip::kStale) {
    previous_ranges_.assign(scan.ranges.begin(), scan.ranges.end());
    has_previous_ = true;
    if (std::isfinite(scan.t_s)) previous_t_s_ = scan.t_s;
  }
  if (update.skipped != ScanSkip::kNone) {
    ++skipped_[static_cast<std::size_t>(update.skipped)];
    return update;
  }
  ++integrated_;
  ++scan_number_;
  hits_.clear();
  misses_.clear();
  const Eigen::Matrix3d rotation = scan.attitude.normalized().toRotationMatrix();
  const double depth = 0.25 * grid_.resolution();
  // Rays from one origin share most of their first voxels: queue each voxel once per scan
  // (seen_ marks it; hits are told apart from misses when applied).
  if (seen_.size() != stamp_.size()) seen_.assign(stamp_.size(), 0);
  const auto push_miss = [&](std::int64_t v) {
    auto& mark = seen_[static_cast<std::size_t>(v)];
    if (mark == scan_number_) return;
    mark = scan_number_;
    misses_.push_back(v);
  };
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const float r = scan.ranges[i];
    if (r == 0.0f) continue;
    ++update.rays;
    const Eigen::Vector3d dir = rotation * scan.directions[i];
    if (std::isinf(r)) {
      const Eigen::Vector3d end = scan.origin + scan.max_range_m * dir;
      live_map_walk(grid_, scan.origin, end, push_miss);
      // The max-range voxel itself is free too.
      const Index3 e = grid_.index_of(end);
      if (grid_.contains(e)) misses_.push_back(grid_.linear_index(e));
      continue;
    }
    const Eigen::Vector3d end = scan.origin + (static_cast<double>(r) + depth) * dir;
    live_map_walk(grid_, scan.origin, end, push_miss);
    const Index3 e = grid_.index_of(end);
    if (grid_.contains(e)) hits_.push_back(grid_.linear_index(e));
  }
  const auto apply = [&](std::int64_t v, double delta) {
    const auto s = static_cast<std::size_t>(v);
    if (stamp_[s] == scan_number_ || v < pinned_) return;
    stamp_[s] = scan_number_;
    ++update.updated;
    const VoxelState before = grid_.state(v);
    if (before == VoxelState::kUnknown) ++known_;
    const float value = std::clamp(static_cast<float>(log_odds_[s] + delta),
                                   static_cast<float>(options_.min_log_odds),
                                   static_cast<float>(options_.max_log_odds));
    log_odds_[s] = value;
    const VoxelState after = value > 0.0f ? VoxelState::kOccupied : VoxelState::kFree;
    if (after == before) return;
    grid_.set_state(v, after);
    if (after == VoxelState::kOccupied) {
      update.newly_occupied.push_back(v);
    } else if (before == VoxelState::kOccupied) {
      update.newly_free.push_back(v);
    }
  };
  for (const std::int64_t v : hits_) apply(v, options_.hit_log_odds);
  for (const std::int64_t v : misses_) apply(v, options_.miss_log_odds);
  return update;
}

}  // namespace mavnav::map
