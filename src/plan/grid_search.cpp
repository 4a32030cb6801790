#include "mavnav/plan/grid_search.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <limits>
#include <sstream>

#include "mavnav/core/error.hpp"

namespace mavnav::plan {
namespace {

// Open-list bucket width: 2^25 cost units = 1/64 voxel.
constexpr int kBucketWidthLog2 = 25;
static_assert(FixedPointCosts::kUnitsPerVoxel >> kBucketWidthLog2 == 64);

std::string metres(double v) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(2) << v << " m";
  return s.str();
}

}  // namespace

GridSearch::GridSearch(const map::DistanceField& field) : field_(field) {
  const map::Index3 n = field.grid().size();
  padded_size_ = n + map::Index3::Constant(2);
  stride_y_ = padded_size_.x();
  stride_z_ = std::int64_t{padded_size_.x()} * padded_size_.y();
  moves_ = GridMoves(stride_y_, stride_z_);
  inverse_y_ = ~std::uint64_t{0} / static_cast<std::uint64_t>(stride_y_) + 1;
  inverse_z_ = ~std::uint64_t{0} / static_cast<std::uint64_t>(stride_z_) + 1;
  // The open list stores 32-bit voxel indices; a grid that large (64 GB of search state) could
  // not be searched anyway.
  if (stride_z_ * padded_size_.z() >= (std::int64_t{1} << 32)) {
    throw Error(ErrorKind::kResourceLimit,
                "grid search: " + std::to_string(n.x()) + " x " + std::to_string(n.y()) + " x " +
                    std::to_string(n.z()) + " voxels exceed the 2^32-voxel search limit");
  }
}

std::int64_t GridSearch::padded_index(const map::Index3& v) const {
  return (v.x() + 1) + (v.y() + 1) * stride_y_ + (v.z() + 1) * stride_z_;
}

map::Index3 GridSearch::unpadded(std::int64_t padded) const {
  // Division by multiplication with ceil(2⁶⁴ / d): for n, d < 2³² (the constructor bounds the
  // grid), floor(n · inverse / 2⁶⁴) = floor(n / d) exactly, since the rounding error of the
  // inverse, times n, stays below 2⁶⁴.
  const auto divide = [](std::uint64_t n, std::uint64_t inverse) {
    __extension__ using Wide = unsigned __int128;
    return static_cast<std::uint64_t>((static_cast<Wide>(n) * inverse) >> 64);
  };
  const auto p = static_cast<std::uint64_t>(padded);
  const std::uint64_t z = divide(p, inverse_z_);
  const std::uint64_t rest = p - z * static_cast<std::uint64_t>(stride_z_);
  const std::uint64_t y = divide(rest, inverse_y_);
  return {static_cast<int>(rest - y * static_cast<std::uint64_t>(stride_y_)) - 1,
          static_cast<int>(y) - 1, static_cast<int>(z) - 1};
}

const Traversability& GridSearch::traversability(double radius_m) {
  if (by_radius_generation_ != field_.generation()) {
    // The map changed: components can merge or split anywhere, so every radius is rebuilt.
    by_radius_.clear();
    by_radius_generation_ = field_.generation();
  }
  auto& slot = by_radius_[radius_m];
  if (slot) return *slot;
  slot = std::make_unique<Traversability>();
  Traversability& t = *slot;
  t.radius_m = radius_m;
  t.generation = field_.generation();
  const map::VoxelGrid& grid = field_.grid();
  const std::int64_t padded_count = stride_z_ * padded_size_.z();
  t.traversable.assign(static_cast<std::size_t>(padded_count) + kLegalMovesTail, 0);
  // e > 0 && e >= r for a float e and a double r is e >= threshold, the least positive float not
  // below r: one float compare per voxel, which the compiler vectorises.
  float threshold = radius_m > std::numeric_limits<float>::max()
                        ? std::numeric_limits<float>::infinity()
                        : static_cast<float>(radius_m);
  if (static_cast<double>(threshold) < radius_m) {
    threshold = std::nextafter(threshold, std::numeric_limits<float>::infinity());
  }
  threshold = std::max(threshold, std::numeric_limits<float>::denorm_min());
  for (int z = 0; z < grid.size().z(); ++z) {
    for (int y = 0; y < grid.size().y(); ++y) {
      const std::int64_t src = grid.linear_index(map::Index3(0, y, z));
      const std::int64_t dst = padded_index(map::Index3(0, y, z));
      const float* const clearance = &field_.centre_clearances()[src];
      std::uint8_t* const out = &t.traversable[dst];
      for (int x = 0; x < grid.size().x(); ++x) out[x] = clearance[x] >= threshold ? 1 : 0;
    }
  }
  // Components. Under the strict rule a diagonal move needs its whole bounding box traversable,
  // which contains a path of face moves, so the components of the 26-connected move graph are the
  // 6-connected components of the traversable voxels. They are found on runs of traversable voxels
  // along x, joined by union–find with the overlapping runs of the rows below in y and in z: a few
  // sequential passes instead of a flood over every voxel.
  struct Run {
    std::int64_t begin;  // padded index of the first voxel
    std::int32_t length;
  };
  std::vector<Run> runs;
  const std::int64_t row_count = std::int64_t{padded_size_.y()} * padded_size_.z();
  std::vector<std::int64_t> row_first(static_cast<std::size_t>(row_count) + 1, 0);
  {
    // The padding makes every row begin and end with a blocked voxel, so the whole array is
    // scanned as one sequence (8 voxels per load) and no run crosses a row.
    const std::uint8_t* const bytes = t.traversable.data();
    const auto find = [&](std::int64_t from, bool traversable) {
      constexpr std::uint64_t kLowBits = 0x0101010101010101ULL;
      while (from + 8 <= padded_count) {
        std::uint64_t word = 0;
        std::memcpy(&word, bytes + from, sizeof(word));
        if (!traversable) word ^= kLowBits;  // bytes are 0/1: now 1 where blocked
        if (word != 0) return from + std::countr_zero(word) / 8;
        from += 8;
      }
      while (from < padded_count && (bytes[from] != 0) != traversable) ++from;
      return from;
    };
    std::int64_t next_row = 0;  // rows before it have their first run recorded
    for (std::int64_t at = find(0, true); at < padded_count; at = find(at, true)) {
      const std::int64_t end = find(at, false);
      const std::int64_t row = at / stride_y_;
      for (; next_row <= row; ++next_row)
        row_first[next_row] = static_cast<std::int64_t>(runs.size());
      runs.push_back({at, static_cast<std::int32_t>(end - at)});
      at = end;
    }
    for (; next_row <= row_count; ++next_row)
      row_first[next_row] = static_cast<std::int64_t>(runs.size());
  }
  std::vector<std::int32_t> parent(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) parent[i] = static_cast<std::int32_t>(i);
  const auto find = [&](std::int32_t i) {
    while (parent[i] != i) {
      parent[i] = parent[parent[i]];
      i = parent[i];
    }
    return i;
  };
  const auto unite = [&](std::int32_t a, std::int32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);  // smallest index as root: deterministic
  };
  // Joins the runs of `row` with the overlapping runs of `other` (both scanned in x order).
  const auto join_rows = [&](std::int64_t row, std::int64_t other) {
    std::int64_t i = row_first[row];
    std::int64_t j = row_first[other];
    const std::int64_t shift = (row - other) * stride_y_;
    while (i < row_first[row + 1] && j < row_first[other + 1]) {
      const std::int64_t a0 = runs[i].begin - row * stride_y_;
      const std::int64_t a1 = a0 + runs[i].length;
      const std::int64_t b0 = runs[j].begin + shift - row * stride_y_;
      const std::int64_t b1 = b0 + runs[j].length;
      if (a0 < b1 && b0 < a1) unite(static_cast<std::int32_t>(i), static_cast<std::int32_t>(j));
      if (a1 < b1) {
        ++i;
      } else {
        ++j;
      }
    }
  };
  const std::int64_t rows_per_plane = padded_size_.y();
  for (std::int64_t row = 0; row < row_count; ++row) {
    if (row % rows_per_plane != 0) join_rows(row, row - 1);
    if (row >= rows_per_plane) join_rows(row, row - rows_per_plane);
  }
  t.component.assign(static_cast<std::size_t>(padded_count), 0);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::int32_t label = find(static_cast<std::int32_t>(i)) + 1;
    std::fill_n(t.component.begin() + runs[i].begin, runs[i].length, label);
  }
  return t;
}

void GridSearch::fail(const PreparedQuery& query, PlanStatus status, std::string reason,
                      PlanResult& result) const {
  result.status = status;
  result.reason = std::move(reason);
  result.waypoints.clear();
  result.stats.plan_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - query.started)
          .count();
}

bool GridSearch::budget_exceeded(const PreparedQuery& query, const PlanRequest& request,
                                 std::int64_t expanded, PlanResult& result) const {
  if (expanded >= request.budget.max_expansions) {
    fail(
        query, PlanStatus::kBudgetExhausted,
        "expansion budget of " + std::to_string(request.budget.max_expansions) + " nodes exhausted",
        result);
    return true;
  }
  if (expanded % kClockEvery == 0 &&
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - query.started)
              .count() > request.budget.time_ms) {
    fail(query, PlanStatus::kBudgetExhausted,
         "time budget of " + std::to_string(request.budget.time_ms) + " ms exhausted", result);
    return true;
  }
  return false;
}

std::optional<GridSearch::PreparedQuery> GridSearch::prepare(const PlanRequest& request,
                                                             PlanResult& result) {
  PreparedQuery query;
  query.started = std::chrono::steady_clock::now();
  const auto finish = [&](PlanStatus status, std::string reason) {
    fail(query, status, std::move(reason), result);
    return std::nullopt;
  };
  const map::VoxelGrid& grid = field_.grid();
  const double res = grid.resolution();
  if (!request.start.allFinite()) return finish(PlanStatus::kInvalidQuery, "start is not finite");
  if (!request.goal.allFinite()) return finish(PlanStatus::kInvalidQuery, "goal is not finite");
  if (!std::isfinite(request.radius_m) || request.radius_m < 0.0) {
    return finish(PlanStatus::kInvalidQuery, "radius must be a finite number >= 0");
  }
  if (request.unknown != field_.policy()) {
    return finish(PlanStatus::kInvalidQuery,
                  std::string("the distance field treats unknown space as ") +
                      map::to_string(field_.policy()) + ", the query asks for " +
                      map::to_string(request.unknown));
  }
  const Traversability& trav = traversability(request.radius_m);
  query.traversability = &trav;

  // Resolves an endpoint to a traversable voxel whose centre it reaches by a clear segment.
  const auto resolve = [&](const Eigen::Vector3d& p, const char* which, std::int64_t& node,
                           std::string& problem) {
    const map::Index3 v = grid.index_of(p);
    if (!grid.contains(v)) {
      std::ostringstream s;
      s << which << " (" << p.transpose() << ") is outside the map ["
        << grid.bounds_min().transpose() << "] .. [" << grid.bounds_max().transpose() << "]";
      problem = s.str();
      return false;
    }
    const double clearance = field_.clearance(p);
    if (trav.traversable[padded_index(v)] &&
        field_.segment_clear(p, grid.centre(v), request.radius_m)) {
      node = padded_index(v);
      return true;
    }
    if (request.snap_distance_m > 0.0) {
      const int reach = static_cast<int>(std::ceil(request.snap_distance_m / res));
      double best = kInf;
      for (int dz = -reach; dz <= reach; ++dz) {
        for (int dy = -reach; dy <= reach; ++dy) {
          for (int dx = -reach; dx <= reach; ++dx) {
            const map::Index3 w = v + map::Index3(dx, dy, dz);
            if (!grid.contains(w) || !trav.traversable[padded_index(w)]) continue;
            const double d = (grid.centre(w) - p).norm();
            // Ties broken by index order (loop order) for determinism. The snap leg may come
            // closer than the radius but must not cross a blocked cube (path::verify's rule).
            if (d <= request.snap_distance_m && d < best &&
                (clearance <= 0.0 || field_.segment_clear(p, grid.centre(w), 0.0))) {
              best = d;
              node = padded_index(w);
            }
          }
        }
      }
      if (best < kInf) return true;
    }
    std::ostringstream s;
    s << which << " is " << metres(clearance) << " from an obstacle, radius is "
      << metres(request.radius_m);
    if (grid.state(v) != map::VoxelState::kFree)
      s << " (it lies in an " << map::to_string(grid.state(v)) << " voxel)";
    if (request.snap_distance_m > 0.0) {
      s << "; no traversable voxel within the snap distance " << metres(request.snap_distance_m);
    }
    problem = s.str();
    return false;
  };
  std::int64_t start_node = 0;
  std::int64_t goal_node = 0;
  std::string problem;
  if (!resolve(request.start, "start", start_node, problem)) {
    return finish(PlanStatus::kInvalidQuery, problem);
  }
  if (!resolve(request.goal, "goal", goal_node, problem)) {
    return finish(PlanStatus::kInvalidQuery, problem);
  }
  if (trav.component[start_node] != trav.component[goal_node]) {
    return finish(PlanStatus::kNoPath,
                  "start and goal lie in different connected regions of free space at radius " +
                      metres(request.radius_m));
  }
  // The time budget counts from `started`: the per-radius preparation (reused by later queries)
  // is charged to the query that pays for it.
  query.start_node = start_node;
  query.goal_node = goal_node;
  query.search_started = std::chrono::steady_clock::now();
  return query;
}

PlanResult GridSearch::plan(const PlanRequest& request) {
  PlanResult result;
  const std::optional<PreparedQuery> prepared = prepare(request, result);
  if (!prepared) return result;
  const PreparedQuery& query = *prepared;
  const Traversability& trav = *query.traversability;
  const std::int64_t start_node = query.start_node;
  const std::int64_t goal_node = query.goal_node;
  // A* with the octile heuristic.
  const std::uint8_t* const traversable = trav.traversable.data();
  const auto count = static_cast<std::size_t>(stride_z_ * padded_size_.z());
  // Cleared once every 2^26 queries, when the tags wrap.
  const std::uint32_t seen = next_query_tag(state_, g_, count, kMaxTag, query_);
  const std::uint32_t closed = seen + 1;
  const std::uint32_t seen_word = seen << kParentBits;
  // Raw pointers and local copies: the compiler then keeps them in registers across the state,
  // g and heap stores of the inner loop.
  std::uint32_t* const state = &state_[0];
  std::uint64_t* const g_of = &g_[0];
  std::array<std::int64_t, 26> offset{};
  std::array<std::uint64_t, 26> cost{};
  std::array<int, 26> move_x{};
  std::array<int, 26> move_y{};
  std::array<int, 26> move_z{};
  for (int m = 0; m < 26; ++m) {
    offset[m] = moves_.offset[m];
    const Eigen::Vector3i d = moves_.dir[m];
    cost[m] = FixedPointCosts::move(std::abs(d.x()) + std::abs(d.y()) + std::abs(d.z()));
    move_x[m] = d.x();
    move_y[m] = d.y();
    move_z[m] = d.z();
  }
  // unpadded() with the two divisions done by multiplication (the strides fit 32 bits: the
  // constructor bounds the grid below 2^32 voxels).
  const FixedDivisor by_plane(static_cast<std::uint32_t>(stride_z_));
  const FixedDivisor by_row(static_cast<std::uint32_t>(stride_y_));
  const auto coordinates = [&](std::int64_t padded) {
    const auto p = static_cast<std::uint32_t>(padded);
    const std::uint32_t z = by_plane.quotient(p);
    const std::uint32_t rest = p - z * by_plane.divisor();
    const std::uint32_t y = by_row.quotient(rest);
    return map::Index3(static_cast<int>(rest - y * by_row.divisor()), static_cast<int>(y),
                       static_cast<int>(z));
  };
  const map::Index3 goal_v = coordinates(goal_node);
  same_f_.clear();
  state[start_node] = seen_word;
  g_of[start_node] = 0;
  {
    const map::Index3 d = goal_v - coordinates(start_node);
    const std::uint64_t f_start = FixedPointCosts::heuristic(d.x(), d.y(), d.z());
    heap_.reset(f_start, kBucketWidthLog2, 2 * FixedPointCosts::kBody);
    heap_.push({f_start, tie_of(0), static_cast<std::uint32_t>(start_node)});
  }
  bool found = false;
  const std::int64_t max_expansions = request.budget.max_expansions;
  std::int64_t expanded = 0;
  // Entries whose f equals the f last taken from the heap (the open list's minimum: f never
  // decreases along a path, the heuristic being exactly consistent) skip the heap and go on a LIFO
  // stack that is expanded first: in open space most neighbours keep f, and the heap's sift-down
  // was the search's main cost.
  std::uint64_t same_f = 0;
  // An entry waiting in a later bucket is dead once its voxel is closed, or once its g (whose tie
  // word it carries) is no longer the voxel's: g only falls, so a cheaper entry for the voxel
  // exists, with a smaller f, and closes it first. (Two g of one float would keep a dead entry,
  // which the closed test below then skips.)
  struct LiveEntry {
    const std::uint32_t* state;
    const std::uint64_t* g_of;
    std::uint32_t closed;
    void prefetch(const HeapEntry& e) const {
      __builtin_prefetch(&state[e.node]);
      __builtin_prefetch(&g_of[e.node]);
    }
    bool operator()(const HeapEntry& e) const {
      return state[e.node] >> kParentBits != closed && tie_of(g_of[e.node]) == e.tie;
    }
  } live{state, g_of, closed};
  for (;;) {
    HeapEntry top;
    if (!same_f_.empty()) {
      top = same_f_.back();
      same_f_.pop_back();
    } else if (heap_.pop(top, live)) {
      same_f = top.f;
    } else {
      break;
    }
    const std::int64_t node = top.node;
    const std::uint32_t word = state[node];
    if (word >> kParentBits == closed) continue;
    state[node] = (closed << kParentBits) | (word & kParentMask);
    if (node == goal_node) {
      found = true;
      break;
    }
    // The budget is tested in full only every kClockEvery expansions and at the limit.
    ++expanded;
    if (expanded >= max_expansions || expanded % kClockEvery == 0) {
      if (budget_exceeded(query, request, expanded, result)) {
        result.stats.expanded = expanded;
        return result;
      }
    }
    // The heap's next node was pushed long ago and its state and g are rarely still cached:
    // fetching them now overlaps that miss with this expansion (wasted when the same-f stack
    // supplies the next node instead, which is cheap).
    if (const HeapEntry* upcoming = heap_.peek()) {
      __builtin_prefetch(&state[upcoming->node]);
      __builtin_prefetch(&g_of[upcoming->node]);
    }
    const std::uint64_t g_here = g_of[node];
    const map::Index3 to_goal = goal_v - coordinates(node);
    const int tx = to_goal.x();
    const int ty = to_goal.y();
    const int tz = to_goal.z();
    for (std::uint32_t rest = legal_moves(traversable, node, stride_y_, stride_z_); rest != 0;
         rest &= rest - 1) {
      const int m = std::countr_zero(rest);
      const std::int64_t next = node + offset[m];
      const std::uint32_t tag = state[next] >> kParentBits;
      if (tag == closed) continue;
      const std::uint64_t g = g_here + cost[m];
      if (tag != seen || g < g_of[next]) {
        state[next] = seen_word | static_cast<std::uint32_t>(m);
        g_of[next] = g;
        const HeapEntry entry{
            g + FixedPointCosts::heuristic(tx - move_x[m], ty - move_y[m], tz - move_z[m]),
            tie_of(g), static_cast<std::uint32_t>(next)};
        if (entry.f == same_f) {
          same_f_.push_back(entry);
        } else {
          heap_.push(entry);
        }
      }
    }
  }
  result.stats.expanded = expanded;
  if (!found) {
    // Unreachable despite equal labels cannot happen; kept as a safe answer rather than a loop.
    fail(query, PlanStatus::kNoPath, "the search space was exhausted", result);
    return result;
  }
  std::vector<std::int64_t> nodes;
  for (std::int64_t node = goal_node; node != start_node;
       node -= offset[state[node] & kParentMask]) {
    nodes.push_back(node);
  }
  nodes.push_back(start_node);
  std::reverse(nodes.begin(), nodes.end());
  complete(request, query, nodes, result);
  return result;
}

void GridSearch::complete(const PlanRequest& request, const PreparedQuery& query,
                          const std::vector<std::int64_t>& nodes, PlanResult& result) const {
  const map::VoxelGrid& grid = field_.grid();
  result.waypoints.reserve(nodes.size() + 2);
  result.waypoints.push_back(request.start);
  for (const std::int64_t node : nodes) result.waypoints.push_back(grid.centre(unpadded(node)));
  result.waypoints.push_back(request.goal);
  // Drop zero-length segments (start or goal at a voxel centre), keep start and goal exact.
  std::vector<Eigen::Vector3d> compact;
  for (const auto& p : result.waypoints) {
    if (compact.empty() || (p - compact.back()).norm() > 0.0) compact.push_back(p);
  }
  if (compact.size() == 1) compact.push_back(request.goal);
  compact.front() = request.start;
  compact.back() = request.goal;
  result.waypoints = std::move(compact);
  result.length_m = path_length(result.waypoints);
  double min_clearance = kInf;
  for (std::size_t i = 1; i < result.waypoints.size(); ++i) {
    min_clearance = std::min(
        min_clearance, field_.segment_min_clearance(result.waypoints[i - 1], result.waypoints[i]));
  }
  result.min_clearance_m = min_clearance;
  result.status = PlanStatus::kOk;
  result.reason.clear();
  result.stats.plan_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - query.started)
          .count();
}

}  // namespace mavnav::plan
