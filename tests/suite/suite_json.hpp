// Test helper shared by the suite library tests and the `bench suite` CLI tests.
#pragma once

#include <nlohmann/json.hpp>

namespace mavnav::test {

// A suite result without what is measured rather than computed (times, the shard label), so that
// runs with other thread counts or shards can be compared for equality.
inline nlohmann::json suite_json_without_times(nlohmann::json j) {
  j.erase("shard");
  for (auto& row : j["rows"]) {
    row.erase("median_ms");
    row.erase("p90_ms");
  }
  for (auto& q : j["queries"]) q.erase("time_ms");
  return j;
}

}  // namespace mavnav::test
