#include "mavnav/plan/theta.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mavnav::plan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool heap_less(const auto& a, const auto& b) {
  // Min-heap on f; among equal f the deeper node (larger g) first; then the lower index.
  if (a.f != b.f) return a.f > b.f;
  if (a.g != b.g) return a.g < b.g;
  return a.node > b.node;
}

// 3D octile distance in voxels: the grid distance in free space.
double octile(int dx, int dy, int dz) {
  int a = std::abs(dx);
  int b = std::abs(dy);
  int c = std::abs(dz);
  if (a > b) std::swap(a, b);
  if (b > c) std::swap(b, c);
  if (a > b) std::swap(a, b);
  return std::sqrt(3.0) * a + std::sqrt(2.0) * (b - a) + (c - b);
}

}  // namespace

const char* to_string(ThetaHeuristic h) {
  return h == ThetaHeuristic::kOctile ? "octile" : "euclidean";
}

LazyThetaStar::LazyThetaStar(const map::DistanceField& field, ThetaHeuristic heuristic)
    : grid_search_(field), heuristic_(heuristic) {
  const map::Index3 padded = field.grid().size() + map::Index3::Constant(2);
  stride_y_ = padded.x();
  stride_z_ = std::int64_t{padded.x()} * padded.y();
  int m = 0;
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        offset_[m] = dx + dy * stride_y_ + dz * stride_z_;
        cost_[m] = std::sqrt(static_cast<double>(dx * dx + dy * dy + dz * dz));
        for (int bz = std::min(0, dz); bz <= std::max(0, dz); ++bz) {
          for (int by = std::min(0, dy); by <= std::max(0, dy); ++by) {
            for (int bx = std::min(0, dx); bx <= std::max(0, dx); ++bx) {
              if ((bx == 0 && by == 0 && bz == 0) || (bx == dx && by == dy && bz == dz)) continue;
              box_[m].push_back(bx + by * stride_y_ + bz * stride_z_);
            }
          }
        }
        ++m;
      }
    }
  }
}

Eigen::Vector3d LazyThetaStar::centre(std::int64_t node) const {
  return grid_search_.field().grid().centre(grid_search_.unpadded(node));
}

double LazyThetaStar::distance(std::int64_t a, std::int64_t b) const {
  return (grid_search_.unpadded(a) - grid_search_.unpadded(b)).cast<double>().norm();
}

PlanResult LazyThetaStar::plan(const PlanRequest& request) {
  PlanResult result;
  sight_checks_ = 0;
  const std::optional<GridSearch::PreparedQuery> prepared = grid_search_.prepare(request, result);
  if (!prepared) return result;
  const GridSearch::PreparedQuery& query = *prepared;
  const std::uint8_t* traversable = query.traversability->traversable.data();
  const map::DistanceField& field = grid_search_.field();
  const double radius = request.radius_m;
  const std::int64_t start_node = query.start_node;
  const std::int64_t goal_node = query.goal_node;

  const std::size_t padded_count = query.traversability->traversable.size();
  if (g_.size() != padded_count) {
    g_.assign(padded_count, kInf);
    parent_.assign(padded_count, 0);
    verified_.assign(padded_count, 0);
    stamp_.assign(padded_count, 0);
    query_ = 0;
  }
  query_ += 2;
  if (query_ == 0 || query_ + 1 == 0) {  // wrapped: clear once every 2³¹ queries
    std::fill(stamp_.begin(), stamp_.end(), 0U);
    query_ = 2;
  }
  const std::uint32_t seen = query_;
  const std::uint32_t closed = query_ + 1;
  const map::Index3 goal_v = grid_search_.unpadded(goal_node);
  const auto h = [&](std::int64_t node) {
    const map::Index3 d = goal_v - grid_search_.unpadded(node);
    return heuristic_ == ThetaHeuristic::kOctile ? octile(d.x(), d.y(), d.z())
                                                 : d.cast<double>().norm();
  };
  const auto push = [&](double g, std::int64_t node) {
    heap_.push_back({g + h(node), g, node});
    std::push_heap(heap_.begin(), heap_.end(), heap_less<HeapEntry, HeapEntry>);
  };
  // A move between grid neighbours under the strict rule (both directions share the box).
  const auto move_allowed = [&](std::int64_t from, int m) {
    if (!traversable[from + offset_[m]]) return false;
    for (const std::int64_t b : box_[m]) {
      if (!traversable[from + b]) return false;
    }
    return true;
  };

  heap_.clear();
  g_[start_node] = 0.0;
  parent_[start_node] = start_node;
  verified_[start_node] = 1;
  stamp_[start_node] = seen;
  push(0.0, start_node);
  bool found = false;
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), heap_less<HeapEntry, HeapEntry>);
    const HeapEntry top = heap_.back();
    heap_.pop_back();
    const std::int64_t s = top.node;
    if (stamp_[s] == closed || top.g > g_[s]) continue;
    if (grid_search_.budget_exceeded(query, request, ++result.stats.expanded, result)) {
      return result;
    }
    // Lazy step: the parent link was assumed visible when it was set; prove it now.
    if (!verified_[s]) {
      ++sight_checks_;
      if (!field.segment_clear(centre(parent_[s]), centre(s), radius)) {
        double best = kInf;
        std::int64_t best_parent = s;
        for (int m = 0; m < 26; ++m) {
          const std::int64_t n = s + offset_[m];
          if (stamp_[n] != closed || !move_allowed(s, m)) continue;
          const double g = g_[n] + cost_[m];
          if (g < best) {
            best = g;
            best_parent = n;
          }
        }
        // s was generated by a closed grid neighbour, so a fallback always exists.
        g_[s] = best;
        parent_[s] = best_parent;
        verified_[s] = 1;
        if (best > top.g) {
          push(best, s);  // see the header: keeps expanded costs ≤ grid distance
          continue;
        }
      }
      verified_[s] = 1;
    }
    stamp_[s] = closed;
    if (s == goal_node) {
      found = true;
      break;
    }
    const std::int64_t ps = parent_[s];
    const double g_ps = g_[ps];
    for (int m = 0; m < 26; ++m) {
      const std::int64_t n = s + offset_[m];
      if (stamp_[n] == closed || !move_allowed(s, m)) continue;
      if (stamp_[n] != seen) {
        stamp_[n] = seen;
        g_[n] = kInf;
      }
      // Path 2 of Theta*: straight from s's parent, checked when n is expanded.
      const double g = g_ps + distance(ps, n);
      if (g < g_[n]) {
        g_[n] = g;
        parent_[n] = ps;
        verified_[n] = ps == s ? 1 : 0;
        push(g, n);
      }
    }
  }
  if (!found) {
    grid_search_.fail(query, PlanStatus::kNoPath, "the search space was exhausted", result);
    return result;
  }

  std::vector<std::int64_t> chain;
  for (std::int64_t node = goal_node; node != start_node; node = parent_[node]) {
    chain.push_back(node);
  }
  chain.push_back(start_node);
  std::reverse(chain.begin(), chain.end());
  std::vector<Eigen::Vector3d> points;
  points.reserve(chain.size());
  for (const std::int64_t node : chain) points.push_back(centre(node));

  // Join the exact endpoints; prepare() proved start→first centre and last centre→goal clear.
  std::vector<Eigen::Vector3d>& out = result.waypoints;
  out.clear();
  out.push_back(request.start);
  std::size_t first = 0;
  std::size_t last = points.size() - 1;
  if (points.size() >= 2 && field.segment_clear(request.start, points[1], radius)) first = 1;
  if (last > first && field.segment_clear(points[last - 1], request.goal, radius)) --last;
  // A single centre left between two clear segments is dropped when the direct line is clear.
  const bool direct = last == first && field.segment_clear(request.start, request.goal, radius);
  if (!direct) {
    for (std::size_t i = first; i <= last; ++i) out.push_back(points[i]);
  }
  out.push_back(request.goal);
  std::vector<Eigen::Vector3d> compact;
  compact.reserve(out.size());
  for (const auto& p : out) {
    if (compact.empty() || (p - compact.back()).norm() > 0.0) compact.push_back(p);
  }
  if (compact.size() == 1) compact.push_back(request.goal);
  compact.front() = request.start;
  compact.back() = request.goal;
  out = std::move(compact);
  result.length_m = path_length(out);
  double min_clearance = kInf;
  for (std::size_t i = 1; i < out.size(); ++i) {
    // segment_min_clearance is a looser bound than the test every segment passed at r, so a
    // segment proven clear reports at least r.
    double bound = field.segment_min_clearance(out[i - 1], out[i]);
    if (bound < radius && field.segment_clear(out[i - 1], out[i], radius)) bound = radius;
    min_clearance = std::min(min_clearance, bound);
  }
  result.min_clearance_m = min_clearance;
  result.status = PlanStatus::kOk;
  result.reason.clear();
  result.stats.plan_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - query.started)
          .count();
  return result;
}

}  // namespace mavnav::plan
