// Linear-scan reference for theta's open list (BucketedHeap): a pop must return the minimum, under
// the heap's own order, of the entries pushed and not yet popped. Items need `f` and a unique `id`.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

namespace mavnav::plan::testing {

// A liveness test (see CurrentBucket) that keeps every entry: the queue must then pop all of them.
struct AllLive {
  template <typename Entry>
  void prefetch(const Entry& /*entry*/) const {}
  template <typename Entry>
  bool operator()(const Entry& /*entry*/) const {
    return true;
  }
};

// Pops `heap` once into `got` and checks it against the minimum of `live`, which loses that entry.
// Callers stop on HasFatalFailure().
template <class Heap, class Item, class Less>
void pop_live_minimum(Heap& heap, std::vector<Item>& live, Less less, Item& got,
                      const std::string& context) {
  const auto best = std::min_element(live.begin(), live.end(), less);
  const Item expected = *best;
  live.erase(best);
  ASSERT_FALSE(heap.empty()) << context;
  AllLive all;
  ASSERT_TRUE(heap.pop(got, all)) << context;
  ASSERT_EQ(got.id, expected.id) << context;
  ASSERT_EQ(got.f, expected.f) << context;
}

// Pops everything left: the same order as sorting `live`, and the heap ends empty.
template <class Heap, class Item, class Less>
void drain_in_order(Heap& heap, std::vector<Item>& live, Less less) {
  while (!live.empty()) {
    const auto best = std::min_element(live.begin(), live.end(), less);
    const Item expected = *best;
    live.erase(best);
    ASSERT_FALSE(heap.empty());
    AllLive all;
    Item got{};
    ASSERT_TRUE(heap.pop(got, all));
    ASSERT_EQ(got.id, expected.id);
  }
  EXPECT_TRUE(heap.empty());
}

}  // namespace mavnav::plan::testing
