#include "mavnav/plan/classic.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "mavnav/core/error.hpp"
#include "mavnav/path/simplify.hpp"

namespace mavnav::plan {

ClassicPlanner::ClassicPlanner(const map::DistanceField& field, ClassicOptions options)
    : grid_search_(field), options_(options) {
  if (options_.margin_voxels < 0) {
    throw Error(ErrorKind::kBadInput, "classic planner: margin_voxels must be >= 0, got " +
                                          std::to_string(options_.margin_voxels));
  }
}

bool ClassicPlanner::block_free(const map::Index3& v) {
  const map::VoxelGrid& grid = grid_search_.field().grid();
  const map::UnknownPolicy policy = grid_search_.field().policy();
  std::uint8_t& state = block_state_[static_cast<std::size_t>(grid.linear_index(v))];
  if (state != 0) return state == 1;
  const int m = options_.margin_voxels;
  bool free = true;
  for (int dz = -m; dz <= m && free; ++dz) {
    for (int dy = -m; dy <= m && free; ++dy) {
      for (int dx = -m; dx <= m && free; ++dx) {
        const map::Index3 w = v + map::Index3(dx, dy, dz);
        // Outside the map counts as unknown, like everywhere else in the library.
        free = grid.contains(w) ? !grid.blocked(grid.linear_index(w), policy)
                                : policy == map::UnknownPolicy::kFree;
      }
    }
  }
  state = free ? 1 : 2;
  return free;
}

PlanResult ClassicPlanner::plan(const PlanRequest& request) {
  PlanResult result;
  if (!std::isfinite(request.radius_m) || request.radius_m < 0.0) {
    result.status = PlanStatus::kInvalidQuery;
    result.reason = "radius must be a finite number >= 0";
    return result;
  }
  // Endpoints are validated at radius 0: the method's own margin is the 5×5×5 block.
  PlanRequest at_zero = request;
  at_zero.radius_m = 0.0;
  const std::optional<GridSearch::PreparedQuery> prepared = grid_search_.prepare(at_zero, result);
  if (!prepared) {
    // The check ran at radius 0: say so rather than "radius is 0.00 m" for a request at r.
    const std::string zero = ", radius is 0.00 m";
    if (const std::size_t at = result.reason.find(zero); at != std::string::npos) {
      std::ostringstream s;
      s << std::fixed << std::setprecision(2) << " (classic checks its endpoints at radius 0; "
        << "the request's radius is " << request.radius_m << " m)";
      result.reason.erase(at, zero.size());
      result.reason += s.str();
    }
    return result;
  }
  const GridSearch::PreparedQuery& query = *prepared;
  const map::DistanceField& field = grid_search_.field();
  const map::VoxelGrid& grid = field.grid();
  const double res = grid.resolution();
  const auto count = static_cast<std::size_t>(grid.voxel_count());
  if (block_state_.size() != count) {
    block_state_.assign(count, 0);
    visited_.assign(count, 0);
    query_ = 0;
    block_state_generation_ = field.generation();
  }
  if (block_state_generation_ != field.generation()) {
    // A map update: forget the blocks within the margin of the voxels that changed.
    const map::VoxelBox changed = field.changed_since(block_state_generation_);
    if (!changed.empty()) {
      const map::Index3 m = map::Index3::Constant(options_.margin_voxels);
      const map::Index3 lo = (changed.min - m).cwiseMax(map::Index3::Zero());
      const map::Index3 hi = (changed.max + m).cwiseMin(grid.size() - map::Index3::Ones());
      for (int z = lo.z(); z <= hi.z(); ++z) {
        for (int y = lo.y(); y <= hi.y(); ++y) {
          const auto row = static_cast<std::size_t>(grid.linear_index(map::Index3(lo.x(), y, z)));
          std::fill_n(block_state_.begin() + static_cast<std::ptrdiff_t>(row), hi.x() - lo.x() + 1,
                      std::uint8_t{0});
        }
      }
    }
    block_state_generation_ = field.generation();
  }
  if (++query_ == 0) {  // wrapped: clear once every 2³² queries
    std::fill(visited_.begin(), visited_.end(), 0U);
    query_ = 1;
  }
  const map::Index3 start_v = grid_search_.unpadded(query.start_node);
  const map::Index3 goal_v = grid_search_.unpadded(query.goal_node);
  const auto manhattan = [&](const map::Index3& v) {
    return std::abs(goal_v.x() - v.x()) * res + std::abs(goal_v.y() - v.y()) * res +
           std::abs(goal_v.z() - v.z()) * res;
  };

  std::vector<map::Index3> walk{start_v};
  visited_[static_cast<std::size_t>(grid.linear_index(start_v))] = query_;
  map::Index3 current = start_v;
  double g_current = 0.0;
  bool reached = start_v == goal_v;
  while (!reached) {
    if (grid_search_.budget_exceeded(query, request, ++result.stats.expanded, result)) {
      return result;
    }
    bool have_best = false;
    double best_f = 0.0;
    double best_g = 0.0;
    map::Index3 best = current;
    // The code's loop order: x outer, then y, then z, each offset −1, 0, +1.
    for (int dx = -1; dx <= 1 && !reached; ++dx) {
      for (int dy = -1; dy <= 1 && !reached; ++dy) {
        for (int dz = -1; dz <= 1 && !reached; ++dz) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const map::Index3 n = current + map::Index3(dx, dy, dz);
          if (!grid.contains(n) || !block_free(n)) continue;
          if (visited_[static_cast<std::size_t>(grid.linear_index(n))] == query_) continue;
          if (n == goal_v) {
            reached = true;
            break;
          }
          const double step =
              std::sqrt(std::abs(dx) * res + std::abs(dy) * res + std::abs(dz) * res);
          const double g = step + g_current;
          const double f = manhattan(n) + g;
          if (!have_best || f < best_f) {  // std::min_element keeps the first minimum
            have_best = true;
            best_f = f;
            best_g = g;
            best = n;
          }
        }
      }
    }
    if (reached) {
      walk.push_back(goal_v);
      break;
    }
    if (!have_best) {
      std::ostringstream s;
      s << "dead end at (" << grid.centre(current).transpose() << ") after " << walk.size()
        << " nodes: no unvisited neighbour has a free 5x5x5 block (the report's planner "
           "deadlocks here)";
      grid_search_.fail(query, PlanStatus::kNoPath, s.str(), result);
      return result;
    }
    current = best;
    g_current = best_g;
    visited_[static_cast<std::size_t>(grid.linear_index(current))] = query_;
    walk.push_back(current);
  }

  path::Path points;
  points.reserve(walk.size() + 2);
  points.push_back(request.start);
  for (const map::Index3& v : walk) points.push_back(grid.centre(v));
  points.push_back(request.goal);
  if (options_.ray_cast && field.segment_clear(request.start, request.goal, 0.0)) {
    points = {request.start, request.goal};
  }
  path::Path compact;
  compact.reserve(points.size());
  for (const auto& p : points) {
    if (compact.empty() || (p - compact.back()).norm() > 0.0) compact.push_back(p);
  }
  if (compact.size() == 1) compact.push_back(request.goal);
  if (options_.remove_collinear) compact = path::remove_collinear(compact);
  compact.front() = request.start;
  compact.back() = request.goal;
  result.waypoints = std::move(compact);
  result.length_m = path_length(result.waypoints);
  // The clearance the swept-sphere test proves, as every path report measures it.
  result.min_clearance_m = path::measure(result.waypoints, field).min_clearance_m;
  result.stats.plan_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - query.started)
          .count();
  // The method's margin is its block, not the radius: an ok answer must still keep the radius.
  const std::string problem =
      path::verify(result.waypoints, request.start, request.goal, field, request.radius_m);
  if (!problem.empty() && !options_.accept_below_radius) {
    std::ostringstream s;
    s << "the classic path keeps only " << result.min_clearance_m
      << " m from obstacles, less than the radius " << request.radius_m
      << " m (its margin is a fixed block of " << 2 * options_.margin_voxels + 1
      << " voxels a side): " << problem;
    result.status = PlanStatus::kNoPath;
    result.reason = s.str();
    return result;
  }
  result.status = PlanStatus::kOk;
  result.reason.clear();
  return result;
}

}  // namespace mavnav::plan
