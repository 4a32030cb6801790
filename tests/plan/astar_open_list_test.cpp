// The open lists of the grid planners against an independent order: std::stable_sort of the same
// keys. BucketedHeap must pop exactly the sorted sequence (for a strict total order) whatever the
// bucket width, including keys below the last pop (any-angle f can drop) and keys past the last
// bucket; FourAryHeap::assign_from must heapify any input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "heap_reference.hpp"
#include "mavnav/map/generate.hpp"
#include "mavnav/plan/grid_search.hpp"

namespace mavnav::plan {
namespace {

struct Item {
  double f;
  std::uint32_t id;
};
struct Lower {
  bool operator()(const Item& a, const Item& b) const {
    return a.f < b.f || (a.f == b.f && a.id < b.id);
  }
};

// Interleaved pushes and pops (a query-like pattern): every pop must return the minimum of the
// entries pushed so far and not yet popped, found here by a linear scan.
void check_interleaved(double width, double key_span, bool monotone, std::uint64_t seed) {
  BucketedHeap<Item, Lower> heap;
  map::SplitMix64 rng(seed);
  for (int round = 0; round < 3; ++round) {  // reuse across "queries"
    heap.reset(0.0, width);
    std::vector<Item> live;
    double last = 0.0;
    std::uint32_t next_id = 0;
    for (int step = 0; step < 4000; ++step) {
      const bool do_push = live.empty() || rng.uniform() < 0.6;
      if (do_push) {
        // Monotone: keys at or above the last pop (A*); otherwise anywhere from 0 (theta).
        const double low = monotone ? last : 0.0;
        // Quantised keys, so equal f (broken by id) is common.
        const double f = low + std::floor(rng.uniform() * key_span * 8.0) / 8.0;
        const Item item{f, next_id++};
        heap.push(item);
        live.push_back(item);
      } else {
        Item got{};
        testing::pop_live_minimum(
            heap, live, Lower{}, got,
            "width " + std::to_string(width) + " step " + std::to_string(step));
        if (::testing::Test::HasFatalFailure()) return;
        last = got.f;
      }
    }
    testing::drain_in_order(heap, live, Lower{});
  }
}

TEST(AstarOpenList, BucketedHeapPopsTheMinimumWithMonotoneKeys) {
  for (const double width : {0.015625, 0.25, 1.0, 100.0}) check_interleaved(width, 5.0, true, 7);
}

TEST(AstarOpenList, BucketedHeapPopsTheMinimumWhenKeysDrop) {
  for (const double width : {0.015625, 0.25, 3.0}) check_interleaved(width, 40.0, false, 11);
}

TEST(AstarOpenList, BucketedHeapKeysPastTheLastBucket) {
  // Width 1e-6: keys up to 50 lie far past kMaxBuckets widths and share the overflow bucket.
  check_interleaved(1e-6, 50.0, true, 13);
}

// Queries that together push more than kPushesBeforeRelease entries: the reset that gives the
// storage back must leave a queue that still pops in exact order (sorted by an independent sort).
TEST(AstarOpenList, BucketedHeapStaysExactAcrossAStorageRelease) {
  using Heap = BucketedHeap<Item, Lower>;
  const std::size_t per_query = Heap::kPushesBeforeRelease / 2 + 1;
  map::SplitMix64 rng(17);
  Heap heap;
  for (int query = 0; query < 4; ++query) {  // the third reset releases
    heap.reset(0.0, 1.0 / 64.0);
    std::vector<Item> items;
    items.reserve(per_query);
    for (std::size_t i = 0; i < per_query; ++i) {
      items.push_back({std::floor(rng.uniform() * 4096.0) / 64.0, static_cast<std::uint32_t>(i)});
      heap.push(items.back());
    }
    std::sort(items.begin(), items.end(), Lower{});
    for (const Item& expected : items) {
      ASSERT_FALSE(heap.empty());
      const Item got = heap.pop();
      ASSERT_EQ(got.id, expected.id) << "query " << query;
    }
    EXPECT_TRUE(heap.empty());
  }
}

TEST(AstarOpenList, FourAryHeapAssignFromHeapifies) {
  map::SplitMix64 rng(3);
  FourAryHeap<Item, Lower> heap;
  for (const int n : {0, 1, 2, 5, 17, 1000}) {
    std::vector<Item> items;
    items.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      items.push_back({std::floor(rng.uniform() * 50.0), static_cast<std::uint32_t>(i)});
    }
    std::vector<Item> sorted = items;
    std::sort(sorted.begin(), sorted.end(), Lower{});
    heap.assign_from(items);
    EXPECT_TRUE(items.empty());
    for (const Item& expected : sorted) {
      ASSERT_FALSE(heap.empty());
      EXPECT_EQ(heap.pop().id, expected.id);
    }
    EXPECT_TRUE(heap.empty());
  }
}

}  // namespace
}  // namespace mavnav::plan
