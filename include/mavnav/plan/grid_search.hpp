// Optimal search on the 26-connected voxel grid with a metric safety radius.
//
// A voxel is traversable when its centre's clearance is at least r (r = 0: simply not blocked). A
// move to one of the 26 neighbours costs 1, √2 or √3 voxels and is allowed only when every voxel
// of the move's bounding box is traversable — the Moving AI 3D rule, under which every point of
// the move keeps clearance ≥ r (see map/distance_field.hpp). The search state lives in flat arrays
// over the grid padded by one blocked layer (no bounds checks in the inner loop), stamped per query
// so nothing is cleared between queries; connected components of the traversable voxels are
// labelled once per radius, so an unreachable goal is answered without a search.
#pragma once

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "mavnav/core/error.hpp"

#include "mavnav/plan/grid_moves.hpp"
#include "mavnav/plan/planner.hpp"

namespace mavnav::plan {

// Traversable voxels and their connected components for one radius (padded layout).
struct Traversability {
  double radius_m = 0.0;
  // DistanceField::generation() it was built from: caches derived from it (jps's bit rows,
  // theta's free cells) compare it to know they are stale.
  std::uint64_t generation = 0;
  // 0/1 per padded voxel, followed by kLegalMovesTail zero bytes (for legal_moves()).
  std::vector<std::uint8_t> traversable;
  std::vector<std::int32_t> component;  // 0 = not traversable; one per padded voxel
};

// Per-voxel search state, zero-initialised by calloc: the pages of a large map that a search never
// reaches are never touched (a 67 M-voxel map's 1 GB of records costs only what the searches use),
// and all-zero is a valid state (stamp 0 = not seen by any query). T must be trivially copyable.
template <typename T>
class ZeroedBuffer {
  static_assert(std::is_trivially_copyable_v<T>, "calloc'ed records must be trivially copyable");

 public:
  [[nodiscard]] std::size_t size() const { return size_; }
  // Reallocates to n zeroed records; throws mavnav::Error(kResourceLimit) when memory runs out.
  void reset(std::size_t n) {
    data_.reset();
    size_ = 0;
    void* p = std::calloc(n, sizeof(T));
    if (p == nullptr) {
      throw Error(ErrorKind::kResourceLimit, "grid search: cannot allocate " +
                                                 std::to_string(n * sizeof(T) >> 20) +
                                                 " MB of search state");
    }
    data_.reset(static_cast<T*>(p));
    size_ = n;
  }
  void zero() { std::memset(static_cast<void*>(data_.get()), 0, size_ * sizeof(T)); }
  T& operator[](std::int64_t i) { return data_[i]; }
  const T& operator[](std::int64_t i) const { return data_[i]; }

 private:
  struct Free {
    void operator()(T* p) const { std::free(p); }
  };
  std::unique_ptr<T[], Free> data_;
  std::size_t size_ = 0;
};

// Per-query tags instead of clearing the workspace (astar, theta): a voxel's state word holds the
// tag of the last query that saw it, 2·k for "seen" and 2·k + 1 for "closed". Sizes `state` and
// `records` (per-voxel data valid only where the tag says seen, so never cleared) for `count`
// voxels, and returns this query's "seen" tag; when the "closed" tag would pass `max_tag`, clears
// `state` once and starts again at 2 (0 and 1 stay "never seen": the zeroed state).
template <class StateBuffer, class RecordBuffer>
std::uint32_t next_query_tag(StateBuffer& state, RecordBuffer& records, std::size_t count,
                             std::uint32_t max_tag, std::uint32_t& query) {
  if (state.size() != count) {
    state.reset(count);
    records.reset(count);
    query = 0;
  }
  query += 2;
  if (query + 1 > max_tag || query < 2) {
    state.zero();
    query = 2;
  }
  return query;
}

// The open list of the grid planners: a 4-ary min-heap (half the depth of a binary heap, and a
// node's four children share a cache line or two). `Before(a, b)` is true when a pops first (a
// strict weak order). The heap is deterministic, so the same pushes and pops give the same
// sequence; with a strict total order (jps, theta) that sequence depends on the entries alone.
template <typename Entry, typename Before>
class FourAryHeap {
 public:
  void clear() { items_.clear(); }
  // Empties the heap and gives its storage back.
  void release() { std::vector<Entry>().swap(items_); }
  [[nodiscard]] bool empty() const { return items_.empty(); }
  [[nodiscard]] std::size_t size() const { return items_.size(); }
  // The entry pop() returns next; requires !empty().
  [[nodiscard]] const Entry& top() const { return items_.front(); }
  void push(const Entry& entry) {
    std::size_t i = items_.size();
    items_.push_back(entry);
    while (i > 0) {
      const std::size_t up = (i - 1) / 4;
      if (!Before{}(entry, items_[up])) break;
      items_[i] = items_[up];
      i = up;
    }
    items_[i] = entry;
  }
  Entry pop() {
    const Entry top = items_.front();
    const Entry last = items_.back();
    items_.pop_back();
    if (!items_.empty()) sift_down(0, last);
    return top;
  }

 private:
  // Moves `moving` down from `hole` until no child of its slot comes before it, then stores it.
  void sift_down(std::size_t hole, const Entry moving) {
    const std::size_t n = items_.size();
    for (;;) {
      const std::size_t first = 4 * hole + 1;
      if (first >= n) break;
      std::size_t best = first;
      const std::size_t end = std::min(first + 4, n);
      for (std::size_t c = first + 1; c < end; ++c) {
        if (Before{}(items_[c], items_[best])) best = c;
      }
      if (!Before{}(items_[best], moving)) break;
      items_[hole] = items_[best];
      hole = best;
    }
    items_[hole] = moving;
  }

  std::vector<Entry> items_;
};

// Entries a bucketed open list (BucketedHeap, RingBucketQueue) takes between two releases of all
// its storage. Every vector's capacity is at most twice its largest size and every entry it ever
// held was pushed, so the storage kept stays below ≈ 2 × this many entries (64 MiB of 16-byte
// entries) however many queries reuse the queue; without it each of the 65,536 buckets kept its
// own peak, and 10,000 BC1 queries grew the process to 7 GB.
inline constexpr std::size_t kPushesBeforeRelease = std::size_t{1} << 21;

// The current bucket of the bucketed open lists below. When a bucket comes up, its entries are
// filtered by the caller's liveness test and sorted; entries pushed into it after that go to a
// FourAryHeap, and pop() takes the smaller of the sorted run's head and the heap's top, so the
// order is exact. Why: in the open spaces of the Moving AI maps most entries of a bucket are
// dead by the time it comes up (their voxel was closed, or for astar reached by a cheaper path,
// since they were pushed: 80 % of astar's pops on DA1), and most of the rest share one f. Before,
// all of them went through a heap of ≈ 48,000 entries (eight levels per pop); now a dead one
// costs one test, which streams through the bucket with prefetches ahead, and the live ones one
// sort. A liveness test provides `bool operator()(const Entry&)` (false: the entry can never be
// the one that matters, so it may be dropped) and `void prefetch(const Entry&)`.
template <typename Entry, typename Before>
class CurrentBucket {
 public:
  void clear() {
    heap_.clear();
    run_.clear();
    next_ = 0;
  }
  // Empties the bucket and gives its storage back.
  void release() {
    heap_.release();
    std::vector<Entry>().swap(run_);
    next_ = 0;
  }
  [[nodiscard]] bool empty() const { return next_ == run_.size() && heap_.empty(); }
  // The entry pop() returns next; nullptr when empty.
  [[nodiscard]] const Entry* peek() const {
    if (next_ == run_.size()) return heap_.empty() ? nullptr : &heap_.top();
    if (!heap_.empty() && Before{}(heap_.top(), run_[next_])) return &heap_.top();
    return &run_[next_];
  }
  void push(const Entry& entry) { heap_.push(entry); }
  // Makes `bucket`'s live entries the sorted run (the bucket is left empty, with the old run's
  // storage); returns how many were dropped. Requires the run to be exhausted.
  template <class Live>
  std::size_t load(std::vector<Entry>& bucket, Live& live) {
    run_.clear();
    run_.swap(bucket);
    const std::size_t n = run_.size();
    std::size_t kept = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (i + kPrefetchAhead < n) live.prefetch(run_[i + kPrefetchAhead]);
      if (live(run_[i])) run_[kept++] = run_[i];
    }
    run_.resize(kept);
    std::sort(run_.begin(), run_.end(), Before{});
    next_ = 0;
    return n - kept;
  }
  // Requires !empty().
  Entry pop() {
    if (next_ == run_.size() || (!heap_.empty() && Before{}(heap_.top(), run_[next_]))) {
      return heap_.pop();
    }
    return run_[next_++];
  }

 private:
  static constexpr std::size_t kPrefetchAhead = 16;

  FourAryHeap<Entry, Before> heap_;  // entries pushed into the bucket after it came up
  std::vector<Entry> run_;           // its live entries when it came up, sorted
  std::size_t next_ = 0;             // run_[next_] pops next
};

// The open list of `theta`: entries bucketed by a floating key (f) in buckets of a fixed width, the
// lowest non-empty bucket a CurrentBucket and the others plain vectors. A push into a later bucket
// is an append, and the pop order is exact, since every entry of a later bucket has a larger key
// than every entry of the current one (the bucket index is a monotone function of the key). A key
// below the current bucket (any-angle f can drop) is kept in the current one, so order stays
// exact. Keys beyond kMaxBuckets widths share the last bucket.
template <typename Entry, typename Before>
class BucketedHeap {
  static_assert(std::is_floating_point_v<std::remove_cv_t<decltype(Entry::f)>>,
                "BucketedHeap keys are floating; astar's integer keys use RingBucketQueue");

 public:
  static constexpr std::size_t kMaxBuckets = std::size_t{1} << 16;

  // Empties the queue for keys starting at `key_min`; keeps the vectors' storage for the next
  // query unless kPushesBeforeRelease entries went through it since the last release.
  void reset(double key_min, double width) {
    if (pushes_ > kPushesBeforeRelease) {
      std::vector<std::vector<Entry>>().swap(buckets_);
      current_bucket_.release();
      pushes_ = 0;
    }
    for (std::size_t b = current_; b <= highest_ && b < buckets_.size(); ++b) buckets_[b].clear();
    current_bucket_.clear();
    current_ = 0;
    highest_ = 0;
    size_ = 0;
    base_ = key_min;
    inverse_width_ = 1.0 / width;
  }
  // True when no entry is held (dead ones included).
  [[nodiscard]] bool empty() const { return size_ == 0; }
  // The entry pop() returns next when it is in the current bucket, else nullptr (for
  // prefetching: the next bucket is loaded only when the current one runs dry).
  [[nodiscard]] const Entry* peek() const { return current_bucket_.peek(); }
  // Inlined into the search loop (out of line it was ≈ 60 instructions a push); the rare growth
  // of the bucket table stays out of line.
  [[gnu::always_inline]] void push(const Entry& entry) {
    ++size_;
    ++pushes_;
    // The last bucket takes every larger key; once it is the current one, all go to it.
    std::size_t b = current_;
    const double x = (entry.f - base_) * inverse_width_;
    if (x >= double(current_ + 1)) {
      b = x < double(kMaxBuckets - 1) ? static_cast<std::size_t>(x) : kMaxBuckets - 1;
    }
    if (b <= current_) {
      current_bucket_.push(entry);
      return;
    }
    if (b >= buckets_.size()) [[unlikely]]
      grow(b);
    buckets_[b].push_back(entry);
    highest_ = std::max(highest_, b);
  }
  // Pops the first entry in order into `out`, skipping the entries of later buckets for which
  // `live` is false when their bucket comes up (see CurrentBucket; entries pushed into the
  // current bucket are not tested). Returns false when no entry is left.
  template <class Live>
  bool pop(Entry& out, Live& live) {
    while (current_bucket_.empty()) {
      if (size_ == 0) return false;
      do {
        ++current_;
      } while (buckets_[current_].empty());
      size_ -= current_bucket_.load(buckets_[current_], live);
    }
    --size_;
    out = current_bucket_.pop();
    return true;
  }

 private:
  [[gnu::noinline]] void grow(std::size_t b) { buckets_.resize(b + 1); }

  CurrentBucket<Entry, Before> current_bucket_;
  std::vector<std::vector<Entry>> buckets_;
  double base_ = 0.0;
  double inverse_width_ = 1.0;
  std::size_t current_ = 0;
  std::size_t highest_ = 0;
  std::size_t size_ = 0;
  std::size_t pushes_ = 0;
};

// The open list of `astar`: entries keyed by an unsigned integer f, in buckets of 2^w key units
// on a ring of buckets that covers the live keys; the current bucket is a CurrentBucket. A* with
// a consistent heuristic pushes only keys in [f_pop, f_pop + 2·c_max], f_pop being the key it
// last popped and c_max the largest move cost (a move of cost c adds c to g and takes at most c
// off h), and f_pop never decreases; so every live key lies within that spread of the current
// bucket. A key at or below the current bucket goes to the current bucket's heap, a later key is
// appended to its bucket, and a key beyond the ring widens the ring (never for A*'s keys; it
// keeps the order exact for any keys).
template <typename Entry, typename Before>
class RingBucketQueue {
  static_assert(std::is_unsigned_v<std::remove_cv_t<decltype(Entry::f)>>,
                "RingBucketQueue keys are unsigned integers");

 public:
  // Empties the queue for keys from `key_min`, in buckets of 2^width_log2 key units, sized for
  // keys up to `spread` above the last pop; keeps the storage unless kPushesBeforeRelease
  // entries went through it since the last release.
  void reset(std::uint64_t key_min, int width_log2, std::uint64_t spread) {
    if (pushes_ > kPushesBeforeRelease) {
      std::vector<std::vector<Entry>>().swap(ring_);
      current_bucket_.release();
      pushes_ = 0;
    } else if (in_ring_ > 0) {
      for (auto& bucket : ring_) bucket.clear();
    }
    current_bucket_.clear();
    in_ring_ = 0;
    width_log2_ = width_log2;
    const std::uint64_t buckets = (spread >> width_log2) + 2;
    if (ring_.size() < buckets) ring_.resize(std::bit_ceil(buckets));
    mask_ = ring_.size() - 1;
    current_ = key_min >> width_log2;
  }
  // True when no entry is held (dead ones included).
  [[nodiscard]] bool empty() const { return in_ring_ == 0 && current_bucket_.empty(); }
  // The entry pop() returns next when it is in the current bucket, else nullptr (for
  // prefetching: the next bucket is loaded only when the current one runs dry).
  [[nodiscard]] const Entry* peek() const { return current_bucket_.peek(); }
  [[gnu::always_inline]] void push(const Entry& entry) {
    ++pushes_;
    const std::uint64_t b = entry.f >> width_log2_;
    if (b <= current_) {
      current_bucket_.push(entry);
      return;
    }
    if (b - current_ > mask_) [[unlikely]]
      widen(b - current_);
    ring_[b & mask_].push_back(entry);
    ++in_ring_;
  }
  // Pops the first entry in order into `out`, skipping the entries of later buckets for which
  // `live` is false when their bucket comes up (see CurrentBucket; entries pushed into the
  // current bucket are not tested). Returns false when no entry is left.
  template <class Live>
  bool pop(Entry& out, Live& live) {
    while (current_bucket_.empty()) {
      if (in_ring_ == 0) return false;
      do {
        ++current_;
      } while (ring_[current_ & mask_].empty());
      std::vector<Entry>& bucket = ring_[current_ & mask_];
      in_ring_ -= bucket.size();
      current_bucket_.load(bucket, live);
    }
    out = current_bucket_.pop();
    return true;
  }

 private:
  // Rebuckets the ring's entries on a ring long enough for a key `distance` buckets ahead.
  [[gnu::noinline]] void widen(std::uint64_t distance) {
    std::vector<std::vector<Entry>> wider(std::bit_ceil(distance + 1));
    const std::uint64_t wider_mask = wider.size() - 1;
    for (auto& bucket : ring_) {
      for (const Entry& e : bucket) wider[(e.f >> width_log2_) & wider_mask].push_back(e);
    }
    ring_.swap(wider);
    mask_ = wider_mask;
  }

  CurrentBucket<Entry, Before> current_bucket_;
  std::vector<std::vector<Entry>> ring_;  // bucket b at ring_[b & mask_]
  std::uint64_t mask_ = 0;
  std::uint64_t current_ = 0;  // absolute index of the current bucket
  int width_log2_ = 0;
  std::size_t in_ring_ = 0;  // entries in ring_
  std::size_t pushes_ = 0;
};

// Division of 32-bit numbers by a fixed divisor d as one 64×64→128-bit multiplication: with
// M = ⌊(2^64 − 1)/d⌋ + 1, ⌊n/d⌋ = ⌊M·n / 2^64⌋ for every n < 2^32 and 2 ≤ d < 2^32 (Lemire, Kaser
// and Kurz, "Faster remainder by direct computation", 2019). A 32-bit div costs several times as
// much, and `astar` and `theta` need two per expansion to turn a voxel index into coordinates.
class FixedDivisor {
 public:
  explicit FixedDivisor(std::uint32_t d) : divisor_(d), multiplier_(~std::uint64_t{0} / d + 1) {}
  [[nodiscard]] std::uint32_t quotient(std::uint32_t n) const {
    __extension__ using Wide = unsigned __int128;
    return static_cast<std::uint32_t>((static_cast<Wide>(multiplier_) * n) >> 64);
  }
  [[nodiscard]] std::uint32_t divisor() const { return divisor_; }

 private:
  std::uint32_t divisor_;
  std::uint64_t multiplier_;
};

// Nearest integer to a non-negative x (std::lround is not constexpr in C++20).
constexpr std::uint64_t nearest_unit(double x) {
  const auto below = static_cast<std::uint64_t>(x);
  return x - static_cast<double>(below) >= 0.5 ? below + 1 : below;
}

// `astar`'s path costs in fixed point, kUnitsPerVoxel units per voxel. The move costs are
// integers (1, √2, √3 rounded to the nearest unit), so a path's cost is an exact sum whatever the
// order of its moves (equal costs are exactly equal: ties need no tolerance), and heuristic() is
// exactly the obstacle-free distance under those integer costs, hence exactly consistent. Each
// move's rounding is at most 2^-32 of its cost, so the optimum in these units is within 2^-31
// (relative) of the real one. g stays below 2^64 units for any path of fewer than 2^32 moves.
struct FixedPointCosts {
  static constexpr std::uint64_t kUnitsPerVoxel = std::uint64_t{1} << 31;
  static constexpr std::uint64_t kAxis = kUnitsPerVoxel;
  static constexpr std::uint64_t kFace = nearest_unit(kSqrt2 * kUnitsPerVoxel);
  static constexpr std::uint64_t kBody = nearest_unit(kSqrt3 * kUnitsPerVoxel);
  // Cost of a move that changes `axes` (1, 2 or 3) coordinates.
  static constexpr std::uint64_t move(int axes) {
    return axes == 1 ? kAxis : (axes == 2 ? kFace : kBody);
  }
  // Octile distance of the voxel offset: with a ≤ b ≤ c the |offsets|, a body diagonals, b − a
  // face diagonals and c − b axis moves, i.e. (kBody − kFace)·a + (kFace − kAxis)·b + kAxis·c.
  static std::uint64_t heuristic(int dx, int dy, int dz) {
    const auto a = static_cast<std::uint64_t>(dx < 0 ? -dx : dx);
    const auto b = static_cast<std::uint64_t>(dy < 0 ? -dy : dy);
    const auto c = static_cast<std::uint64_t>(dz < 0 ? -dz : dz);
    const std::uint64_t high = std::max(std::max(a, b), c);
    const std::uint64_t low = std::min(std::min(a, b), c);
    const std::uint64_t middle = a + b + c - high - low;
    return (kBody - kFace) * low + (kFace - kAxis) * middle + kAxis * high;
  }
};

class GridSearch : public Planner {
 public:
  // `field` must outlive the planner. Throws mavnav::Error(kResourceLimit) for a grid of 2³² or
  // more voxels (with the padding).
  explicit GridSearch(const map::DistanceField& field);
  [[nodiscard]] std::string name() const override { return "astar"; }
  PlanResult plan(const PlanRequest& request) override;

  // Padded-grid helpers (public for tests and other grid planners).
  [[nodiscard]] std::int64_t padded_index(const map::Index3& v) const;
  [[nodiscard]] map::Index3 unpadded(std::int64_t padded) const;
  // Built on first use per radius and kept until the field's generation changes (an update of
  // the map): then every radius is rebuilt on its next use, so no query sees a stale one.
  const Traversability& traversability(double radius_m);

  // The steps every grid planner shares. prepare() validates the query, resolves start and goal to
  // traversable voxels and rejects unreachable goals by their component; on failure it fills
  // `result` and returns nothing. budget_exceeded() is called once per expansion; it reads the
  // clock every kClockEvery expansions and counts the time from `started`, so the per-radius
  // preparation is charged to the query's time budget. complete() turns
  // a chain of padded voxel indices (start … goal; consecutive nodes joined by straight runs of
  // valid moves) into the result's waypoints, length and clearance.
  struct PreparedQuery {
    const Traversability* traversability = nullptr;
    std::int64_t start_node = 0;
    std::int64_t goal_node = 0;
    std::chrono::steady_clock::time_point started;
    std::chrono::steady_clock::time_point search_started;
  };
  std::optional<PreparedQuery> prepare(const PlanRequest& request, PlanResult& result);
  // An expansion costs 0.1–10 µs (a jump-point scan, a line of sight): 128 of them stay well
  // inside the 10 ms a time budget may overshoot.
  static constexpr std::int64_t kClockEvery = 128;
  bool budget_exceeded(const PreparedQuery& query, const PlanRequest& request,
                       std::int64_t expanded, PlanResult& result) const;
  void complete(const PlanRequest& request, const PreparedQuery& query,
                const std::vector<std::int64_t>& nodes, PlanResult& result) const;
  void fail(const PreparedQuery& query, PlanStatus status, std::string reason,
            PlanResult& result) const;
  [[nodiscard]] const map::DistanceField& field() const { return field_; }

 private:
  // 16 bytes, so a node's four children in the heap span one cache line. The search reads g from
  // the g array: with a consistent heuristic a voxel's first entry to pop carries its best g
  // (a better g means a smaller f), so later entries of a closed voxel are simply skipped. Equal
  // f pops deeper first: `tie` is the complement of the bits of g as a float (monotone in g).
  struct HeapEntry {
    std::uint64_t f;  // g + h in cost units
    std::uint32_t tie;
    std::uint32_t node;
  };
  struct PopsFirst {
    bool operator()(const HeapEntry& a, const HeapEntry& b) const {
      // Bitwise, not short-circuit: no branch on the tie in the heap's sift loops.
      return (a.f < b.f) | ((a.f == b.f) & (a.tie < b.tie));
    }
  };
  // The tie word of an entry with cost g: the complemented bits of g as a float (positive floats
  // order as their bits; g is halved so the signed conversion cannot overflow).
  static std::uint32_t tie_of(std::uint64_t g) {
    return ~std::bit_cast<std::uint32_t>(static_cast<float>(static_cast<std::int64_t>(g >> 1)));
  }
  // A voxel's search state in two arrays, split by how often it is read: a 4-byte state word
  // that every neighbour test reads first (four times as many voxels per cache line as a
  // 16-byte record), and g, read only for voxels this query has already seen.
  static constexpr int kParentBits = 5;  // move index 0..25 into the voxel
  static constexpr std::uint32_t kParentMask = (std::uint32_t{1} << kParentBits) - 1;
  // Largest tag a state word holds (tags: 2·query = seen this query, 2·query + 1 = closed).
  static constexpr std::uint32_t kMaxTag = (std::uint32_t{1} << (32 - kParentBits)) - 1;
  const map::DistanceField& field_;
  map::Index3 padded_size_;
  std::int64_t stride_y_;
  std::int64_t stride_z_;
  std::uint64_t inverse_y_ = 0;  // ceil(2⁶⁴ / stride), for unpadded()
  std::uint64_t inverse_z_ = 0;
  std::map<double, std::unique_ptr<Traversability>> by_radius_;
  std::uint64_t by_radius_generation_ = 0;  // the field's generation by_radius_ was built at
  // Search workspace, reused across queries.
  ZeroedBuffer<std::uint32_t> state_;  // tag << kParentBits | parent move
  ZeroedBuffer<std::uint64_t> g_;      // cost units; valid where the tag says seen this query
  std::uint32_t query_ = 0;
  RingBucketQueue<HeapEntry, PopsFirst> heap_;
  std::vector<HeapEntry> same_f_;  // entries with the f of the node being expanded (LIFO)
  GridMoves moves_;
};

}  // namespace mavnav::plan
