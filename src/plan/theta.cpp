#include "mavnav/plan/theta.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

namespace mavnav::plan {
namespace {

// Open-list bucket width (voxels of f), as in astar.
constexpr double kBucketWidth = 0.015625;

// Equal f pops the deeper node first (larger g: the complemented bits of g as a float, which for
// g ≥ 0 are monotone in g), then the lower index.
std::uint64_t pop_order(double g, std::uint32_t node) {
  const std::uint32_t tie = ~std::bit_cast<std::uint32_t>(static_cast<float>(g));
  return (std::uint64_t{tie} << 32) | node;
}

// octile_distance() without its data-dependent swaps (same sorted values, same expression, so
// the same bits).
double octile(int dx, int dy, int dz) {
  const int a = std::abs(dx);
  const int b = std::abs(dy);
  const int c = std::abs(dz);
  const int high = std::max(std::max(a, b), c);
  const int low = std::min(std::min(a, b), c);
  const int middle = a + b + c - high - low;
  return kSqrt3 * low + kSqrt2 * (middle - low) + (high - middle);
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
  moves_ = GridMoves(stride_y_, stride_z_);
}

Eigen::Vector3d LazyThetaStar::centre(std::int64_t node) const {
  return grid_search_.field().grid().centre(grid_search_.unpadded(node));
}

const std::vector<std::uint8_t>& LazyThetaStar::free_cells(const Traversability& traversability) {
  if (free_cells_generation_ != traversability.generation) {
    free_cells_by_radius_.clear();  // the map was updated
    free_cells_generation_ = traversability.generation;
  }
  std::vector<std::uint8_t>& cells = free_cells_by_radius_[traversability.radius_m];
  if (!cells.empty()) return cells;
  const std::size_t n = traversability.component.size();
  cells.assign(n, 0);
  // Three passes, one per axis, each ANDing a cell with its neighbour one step up that axis
  // (bit S of lo + step is the same cell shape moved along the axis); the padding is blocked, so
  // the last planes need no neighbour. Restrict pointers: byte stores may alias anything, and
  // without them the passes are not vectorised (≈ 40 instructions a voxel instead of ≈ 2).
  const std::uint8_t* __restrict const t = traversability.traversable.data();
  std::uint8_t* __restrict const out = cells.data();
  const auto sy = static_cast<std::size_t>(stride_y_);
  const auto sz = static_cast<std::size_t>(stride_z_);
  for (std::size_t v = 0; v + 1 < n; ++v) {
    out[v] = static_cast<std::uint8_t>(t[v] | ((t[v] & t[v + 1]) << 1));
  }
  // In place: out[v + step] is read before it is extended, and only the bits already final.
  for (std::size_t v = 0; v + sy < n; ++v) {
    out[v] = static_cast<std::uint8_t>(out[v] | ((out[v] & out[v + sy] & 3U) << 2));
  }
  for (std::size_t v = 0; v + sz < n; ++v) {
    out[v] = static_cast<std::uint8_t>(out[v] | ((out[v] & out[v + sz] & 15U) << 4));
  }
  return cells;
}

// Why cells_clear() implies DistanceField::segment_clear (distance_field.cpp) for two voxel
// centres a ≠ b at radius r: segment_clear returns false only (i) when a cell piece of its walk
// has piece_bound < max(r, 1e-9·res), or (ii) when the clearance of b is below that; every other
// exit returns true. (ii): b is a traversable centre, and clearance() of a lattice point is its
// centre clearance E(b) ≥ r, and E > 0 of a free voxel is ≥ half a voxel ≫ 1e-9·res. (i):
// piece_bound is at least the minimum of E over the piece's cell corners, so it suffices that
// every cell its walk can visit has traversable corners only. The walk visits, in centre
// coordinates along the segment, the cell containing each piece: width 0 on an axis the segment
// does not move along (its coordinate is then computed exactly, both ends having the same
// integer), and on a moving axis the cell ahead in the direction of motion. Rounding (≈ 1e-15)
// and the walk's lattice tolerance (1e-9) can only shift a piece across a lattice plane where the
// exact segment crosses it: where one axis crosses alone, the other coordinates are at least
// 1/|d| > 1e-9 from an integer (d the integer segment), so only the crossing axis is ambiguous,
// and the cells on both sides are visited here anyway; where several axes cross at once, every
// combination of before/after on those axes is checked below. One more shift: a walk (re)started
// within ≈ 1e-9·|d| voxel of the far end, on a moving axis within the lattice tolerance of its
// last plane, takes the cell beyond the end. It cannot start there when both ends have E ≥ r +
// 1e-4 voxel, which line_of_sight() requires first: segment_clear's sphere tracing returns true
// at such a point, whose clearance bound is ≥ E(end) − |p − end| (the end is a corner of its box)
// and so meets its sum test. Everything is integer arithmetic:
// the crossings of axis i lie at t = k / |d_i|, compared as k · D / |d_i| with D = ∏ |d_i|
// (< 2³², the grid being smaller).
bool LazyThetaStar::cells_clear(const std::uint8_t* free_cells, std::int64_t from,
                                const map::Index3& from_v, const map::Index3& to_v) const {
  const map::Index3 d = to_v - from_v;
  const std::array<std::int64_t, 3> stride = {1, stride_y_, stride_z_};
  std::array<std::int64_t, 3> step{};    // index change of a crossing
  std::array<std::int64_t, 3> period{};  // scaled time between crossings
  std::array<std::int64_t, 3> next{};    // scaled time of the next crossing
  std::int64_t lo = from;                // padded index of the current cell's lower corner
  unsigned shape = 0;
  std::int64_t end = 1;
  for (int i = 0; i < 3; ++i) {
    if (d[i] != 0) {
      shape |= 1U << i;
      end *= std::abs(d[i]);
    }
  }
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0) {
      next[i] = std::numeric_limits<std::int64_t>::max();
      continue;
    }
    step[i] = d[i] > 0 ? stride[i] : -stride[i];
    if (d[i] < 0) lo -= stride[i];
    period[i] = end / std::abs(d[i]);
    next[i] = period[i];
  }
  const auto bit = static_cast<std::uint8_t>(1U << shape);
  if ((free_cells[lo] & bit) == 0) return false;
  // At most |d|₁ crossings: each round advances at least one axis.
  for (;;) {
    const std::int64_t t = std::min(std::min(next[0], next[1]), next[2]);
    if (t >= end) return true;
    const bool cx = next[0] == t;
    const bool cy = next[1] == t;
    const bool cz = next[2] == t;
    const std::int64_t sx = cx ? step[0] : 0;
    const std::int64_t sy = cy ? step[1] : 0;
    const std::int64_t sz = cz ? step[2] : 0;
    if (int(cx) + int(cy) + int(cz) > 1) {
      // A lattice edge or point: every cell around it that rounding could visit.
      for (const std::int64_t around : {sx, sy, sz, sx + sy, sx + sz, sy + sz}) {
        if (around != 0 && (free_cells[lo + around] & bit) == 0) return false;
      }
    }
    lo += sx + sy + sz;
    if ((free_cells[lo] & bit) == 0) return false;
    next[0] += cx ? period[0] : 0;
    next[1] += cy ? period[1] : 0;
    next[2] += cz ? period[2] : 0;
  }
}

// A sufficient test for segment_clear(centre(from), centre(to), r) to be false, walking the voxel
// cubes the segment passes through (their faces lie halfway between centres: axis i is crossed
// at t = (2k − 1) / (2|d_i|), in units of 1 / (2D) at (2k − 1)·D/|d_i|), and where several axes
// are crossed at once also the cubes it touches beside its path. For each such cube c the segment
// has a point of true clearance ≤ E(c) + δ (δ = distance from c's centre to the segment), and 0
// when c is blocked (the point lies in or on its cube). segment_clear is sound (true only if
// every point keeps clearance ≥ r, r = 0 meaning > 0), so either makes it false: a blocked cube,
// or E(c) + δ below r by more than the rounding of E (toward zero, to float) and of δ.
bool LazyThetaStar::sight_blocked(const std::uint8_t* traversable, std::int64_t from,
                                  const map::Index3& from_v, const map::Index3& to_v,
                                  double radius) const {
  const map::DistanceField& field = grid_search_.field();
  const map::VoxelGrid& grid = field.grid();
  const double res = grid.resolution();
  const map::Index3 d = to_v - from_v;
  const std::array<std::int64_t, 3> stride = {1, stride_y_, stride_z_};
  std::array<std::int64_t, 3> step{};
  std::array<std::int64_t, 3> period{};
  std::array<std::int64_t, 3> next{};
  std::int64_t half_periods = 1;  // D
  for (int i = 0; i < 3; ++i) {
    if (d[i] != 0) half_periods *= std::abs(d[i]);
  }
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0) {
      next[i] = std::numeric_limits<std::int64_t>::max();
      continue;
    }
    step[i] = d[i] > 0 ? stride[i] : -stride[i];
    period[i] = 2 * (half_periods / std::abs(d[i]));
    next[i] = period[i] / 2;
  }
  const std::int64_t end = 2 * half_periods;
  const Eigen::Vector3d direction = d.cast<double>();
  const double length2 = direction.squaredNorm();
  // Whether cube `index` (padded coordinates `cube_v`), which the segment enters or touches,
  // proves it blocked.
  const auto refutes = [&](std::int64_t index, const map::Index3& cube_v) {
    if (traversable[index] != 0) return false;  // E ≥ r: no bound below r from it
    const map::Index3 c = cube_v - map::Index3::Ones();
    if (!grid.contains(c)) return field.policy() == map::UnknownPolicy::kOccupied;
    const double e = field.centre_clearance(c);
    if (e == 0.0) return true;  // the segment meets a blocked cube
    const Eigen::Vector3d w = (cube_v - from_v).cast<double>();
    const double t = std::clamp(w.dot(direction) / length2, 0.0, 1.0);
    const double bound = e + (w - t * direction).norm() * res;
    return bound * (1.0 + 1e-6) + 1e-6 * res < radius;
  };
  std::int64_t cube = from;
  map::Index3 at = from_v;  // padded coordinates of `cube`
  for (;;) {
    const std::int64_t t = std::min(std::min(next[0], next[1]), next[2]);
    if (t >= end) return false;
    const bool cx = next[0] == t;
    const bool cy = next[1] == t;
    const bool cz = next[2] == t;
    if (int(cx) + int(cy) + int(cz) > 1) {
      // Through an edge or corner of the cubes: it touches those beside its path there.
      for (int corner = 1; corner < 7; ++corner) {
        const bool mx = (corner & 1) != 0 && cx;
        const bool my = (corner & 2) != 0 && cy;
        const bool mz = (corner & 4) != 0 && cz;
        if (int(mx) + int(my) + int(mz) == 0) continue;
        const map::Index3 beside =
            at + map::Index3(mx ? (d.x() > 0 ? 1 : -1) : 0, my ? (d.y() > 0 ? 1 : -1) : 0,
                             mz ? (d.z() > 0 ? 1 : -1) : 0);
        const std::int64_t index =
            cube + (mx ? step[0] : 0) + (my ? step[1] : 0) + (mz ? step[2] : 0);
        if (refutes(index, beside)) return true;
      }
    }
    for (int i = 0; i < 3; ++i) {
      if (next[i] == t) {
        cube += step[i];
        at[i] += d[i] > 0 ? 1 : -1;
        next[i] += period[i];
      }
    }
    if (refutes(cube, at)) return true;
  }
}

bool LazyThetaStar::line_of_sight(const std::uint8_t* traversable, const std::uint8_t* free_cells,
                                  std::int64_t from, const map::Index3& from_v,
                                  const map::Index3& to_v, double radius, std::int64_t& walks,
                                  bool decide) const {
  const map::DistanceField& field = grid_search_.field();
  const map::VoxelGrid& grid = field.grid();
  const map::Index3 a = from_v - map::Index3::Ones();
  const map::Index3 b = to_v - map::Index3::Ones();
  // Pre-test on the exact centre clearances E (1-Lipschitz): a point at distance t from a's centre
  // keeps max(E(a) − t, E(b) − (L − t)) ≥ (E(a) + E(b) − L) / 2, so when that is ≥ r the segment
  // is clear without walking it. Same r as segment_clear (> 0 for r = 0), and twice its slack:
  // segment_clear starts with the same test on |ab| computed from world coordinates, whose
  // rounding differs from this one's by far less than the extra slack, so whatever passes here
  // passes there.
  const double res = grid.resolution();
  const double r = std::max(radius, 1e-9 * res);
  const double length = (b - a).cast<double>().norm() * res;
  const double clear_a = field.centre_clearance(a);
  const double clear_b = field.centre_clearance(b);
  if (clear_a + clear_b - length >= 2.0 * r + 2e-9 * res) return true;
  // The cell walk needs both ends clear of r by more than the walk's rounding (see cells_clear).
  const double end_margin = 1e-4 * res;
  if (std::min(clear_a, clear_b) >= r + end_margin && cells_clear(free_cells, from, from_v, to_v)) {
    return true;
  }
  if (sight_blocked(traversable, from, from_v, to_v, radius)) return false;
  ++walks;
  return decide && field.segment_clear(grid.centre(a), grid.centre(b), radius);
}

LazyThetaStar::SightVerdict LazyThetaStar::sight_verdict(const map::Index3& a, const map::Index3& b,
                                                         double radius_m) {
  const Traversability& trav = grid_search_.traversability(radius_m);
  const std::uint8_t* const cells = free_cells(trav).data();
  const std::int64_t from = grid_search_.padded_index(a);
  const map::Index3 from_v = a + map::Index3::Ones();
  const map::Index3 to_v = b + map::Index3::Ones();
  std::int64_t walks = 0;
  const bool clear = line_of_sight(trav.traversable.data(), cells, from, from_v, to_v, radius_m,
                                   walks, /*decide=*/false);
  if (walks != 0) return SightVerdict::kUndecided;
  return clear ? SightVerdict::kClear : SightVerdict::kBlocked;
}

PlanResult LazyThetaStar::plan(const PlanRequest& request) {
  PlanResult result;
  sight_checks_ = 0;
  sight_repeats_ = 0;
  sight_walks_ = 0;
  const std::optional<GridSearch::PreparedQuery> prepared = grid_search_.prepare(request, result);
  if (!prepared) return result;
  const GridSearch::PreparedQuery& query = *prepared;
  const Traversability& trav = *query.traversability;
  const std::uint8_t* const traversable = trav.traversable.data();
  const std::uint8_t* const cells = free_cells(trav).data();
  const map::DistanceField& field = grid_search_.field();
  const double radius = request.radius_m;
  const auto start_node = static_cast<std::uint32_t>(query.start_node);
  const auto goal_node = static_cast<std::uint32_t>(query.goal_node);

  const std::size_t count = trav.component.size();
  // Cleared once every 2^30 queries, when the tags wrap.
  const std::uint32_t seen = next_query_tag(state_, links_, count, kMaxTag, query_);
  const std::uint32_t closed = seen + 1;
  const std::uint32_t seen_word = seen << 1;
  const std::uint32_t closed_word = closed << 1;
  // Raw pointers and local copies, kept in registers across the stores of the inner loop.
  std::uint32_t* const state = &state_[0];
  Link* const links = &links_[0];
  std::array<std::int64_t, 26> offset{};
  std::array<double, 26> cost{};
  std::array<int, 26> move_x{};
  std::array<int, 26> move_y{};
  std::array<int, 26> move_z{};
  for (int m = 0; m < 26; ++m) {
    offset[m] = moves_.offset[m];
    cost[m] = moves_.cost[m];
    move_x[m] = moves_.dir[m].x();
    move_y[m] = moves_.dir[m].y();
    move_z[m] = moves_.dir[m].z();
  }
  // Padded coordinates, the two divisions done by multiplication.
  const FixedDivisor by_plane(static_cast<std::uint32_t>(stride_z_));
  const FixedDivisor by_row(static_cast<std::uint32_t>(stride_y_));
  const auto coordinates = [&](std::uint32_t padded) {
    const std::uint32_t z = by_plane.quotient(padded);
    const std::uint32_t rest = padded - z * by_plane.divisor();
    const std::uint32_t y = by_row.quotient(rest);
    return map::Index3(static_cast<int>(rest - y * by_row.divisor()), static_cast<int>(y),
                       static_cast<int>(z));
  };
  const bool use_octile = heuristic_ == ThetaHeuristic::kOctile;
  const auto h = [use_octile](int dx, int dy, int dz) {
    return use_octile ? octile(dx, dy, dz)
                      : std::sqrt(double(std::int64_t{dx} * dx + std::int64_t{dy} * dy +
                                         std::int64_t{dz} * dz));
  };
  const map::Index3 goal_v = coordinates(goal_node);

  state[start_node] = seen_word | 1U;
  links[start_node] = Link{0.0, start_node, kNoNode};
  {
    const map::Index3 d = goal_v - coordinates(start_node);
    const double f_start = h(d.x(), d.y(), d.z());
    heap_.reset(f_start, kBucketWidth);
    heap_.push({f_start, pop_order(0.0, start_node)});
  }
  const std::int64_t max_expansions = request.budget.max_expansions;
  std::int64_t expanded = 0;
  std::int64_t checks = 0;
  std::int64_t repeats = 0;
  std::int64_t walks = 0;
  const auto keep_counters = [&] {
    result.stats.expanded = expanded;
    sight_checks_ = checks;
    sight_repeats_ = repeats;
    sight_walks_ = walks;
  };
  bool found = false;
  // An entry waiting in a later bucket is dead once its voxel is closed: closed voxels stay
  // closed, so it would be skipped below.
  struct LiveEntry {
    const std::uint32_t* state;
    std::uint32_t closed;
    void prefetch(const HeapEntry& e) const {
      __builtin_prefetch(&state[static_cast<std::uint32_t>(e.order)]);
    }
    bool operator()(const HeapEntry& e) const {
      return state[static_cast<std::uint32_t>(e.order)] >> 1 != closed;
    }
  } live{state, closed};
  HeapEntry top{};
  while (heap_.pop(top, live)) {
    const auto s = static_cast<std::uint32_t>(top.order);
    if (state[s] >> 1 == closed) continue;
    Link& current = links[s];
    const map::Index3 v = coordinates(s);
    const int tx = goal_v.x() - v.x();
    const int ty = goal_v.y() - v.y();
    const int tz = goal_v.z() - v.z();
    const double h_s = h(tx, ty, tz);
    // Stale: the node's g improved after this entry was pushed (the same h: the same sum).
    if (top.f > current.g + h_s) continue;
    // The budget is tested in full only every kClockEvery expansions and at the limit.
    ++expanded;
    if (expanded >= max_expansions || expanded % GridSearch::kClockEvery == 0) {
      if (grid_search_.budget_exceeded(query, request, expanded, result)) {
        keep_counters();
        return result;
      }
    }
    // The heap's next node was pushed long ago and is rarely still cached.
    if (const HeapEntry* upcoming = heap_.peek()) {
      const auto next = static_cast<std::uint32_t>(upcoming->order);
      // Its whole 3×3×3 neighbourhood: the neighbour tests of the next expansion miss the cache
      // on the rows above and below otherwise.
      for (const std::int64_t dz : {-stride_z_, std::int64_t{0}, stride_z_}) {
        for (const std::int64_t dy : {-stride_y_, std::int64_t{0}, stride_y_}) {
          __builtin_prefetch(&state[next + dz + dy]);
          __builtin_prefetch(&links[next + dz + dy]);
        }
      }
    }
    const std::uint32_t legal = legal_moves(traversable, s, stride_y_, stride_z_);
    // Lazy step: the parent link was assumed visible when it was set; prove it now.
    if ((state[s] & 1U) == 0) {
      ++checks;
      const bool known_blocked = current.parent == current.blocked_parent;
      repeats += known_blocked ? 1 : 0;
      if (known_blocked || !line_of_sight(traversable, cells, current.parent,
                                          coordinates(current.parent), v, radius, walks)) {
        current.blocked_parent = current.parent;
        double best = kInf;
        std::uint32_t best_parent = s;
        for (std::uint32_t rest = legal; rest != 0; rest &= rest - 1) {
          const int m = std::countr_zero(rest);
          const auto n = static_cast<std::uint32_t>(s + offset[m]);
          if (state[n] >> 1 != closed) continue;
          const double g = links[n].g + cost[m];
          if (g < best) {
            best = g;
            best_parent = n;
          }
        }
        // s was generated by a closed grid neighbour, so a fallback always exists.
        const double g_before = current.g;
        current.g = best;
        current.parent = best_parent;
        state[s] = seen_word | 1U;
        if (best > g_before) {
          heap_.push({best + h_s, pop_order(best, s)});  // see the header
          continue;
        }
      }
    }
    state[s] = closed_word | 1U;
    if (s == goal_node) {
      found = true;
      break;
    }
    const std::uint32_t ps = current.parent;
    const double g_ps = links[ps].g;
    const map::Index3 pv = ps == s ? v : coordinates(ps);
    const int px = v.x() - pv.x();
    const int py = v.y() - pv.y();
    const int pz = v.z() - pv.z();
    const std::uint32_t child_word = seen_word | (ps == s ? 1U : 0U);
    for (std::uint32_t rest = legal; rest != 0; rest &= rest - 1) {
      const int m = std::countr_zero(rest);
      const auto n = static_cast<std::uint32_t>(s + offset[m]);
      const std::uint32_t tag = state[n] >> 1;
      if (tag == closed) continue;
      // Path 2 of Theta*: straight from s's parent, checked when n is expanded.
      const std::int64_t dx = px + move_x[m];
      const std::int64_t dy = py + move_y[m];
      const std::int64_t dz = pz + move_z[m];
      const auto squared = static_cast<double>(dx * dx + dy * dy + dz * dz);
      Link& next = links[n];
      if (tag == seen) {
        // Most neighbours seen before keep their g; rule those out without the square root.
        // g_ps + √q < g(n) needs g(n) > g_ps, and √q ≤ g(n) − g_ps, which the bound widens by
        // far more than the rounding of either side (so exactly the same nodes improve).
        const double room = next.g - g_ps;
        if (!(room > 0.0)) continue;
        const double reach = room + 1e-10 * next.g;
        if (squared > reach * reach) continue;
      }
      const double g = g_ps + std::sqrt(squared);
      if (tag != seen || g < next.g) {
        if (tag != seen) next.blocked_parent = kNoNode;
        next.g = g;
        next.parent = ps;
        state[n] = child_word;
        heap_.push({g + h(tx - move_x[m], ty - move_y[m], tz - move_z[m]), pop_order(g, n)});
      }
    }
  }
  keep_counters();
  if (!found) {
    grid_search_.fail(query, PlanStatus::kNoPath, "the search space was exhausted", result);
    return result;
  }

  std::vector<std::int64_t> chain;
  for (std::uint32_t node = goal_node; node != start_node; node = links[node].parent) {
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
  result.min_clearance_m = proven_min_clearance(field, out, radius);
  result.status = PlanStatus::kOk;
  result.reason.clear();
  result.stats.plan_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - query.started)
          .count();
  return result;
}

}  // namespace mavnav::plan
