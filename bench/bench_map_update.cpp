// Incremental map updates against full rebuilds, in one run: simulated depth scans along a flight
// through a real map, each turned into a batch of voxel changes (scan_changes) and applied with
// DistanceField::update; the full rebuild (DistanceField construction on the same grid) is timed
// in the same process.
//
// Scans: a depth camera of kColumns × kRows rays (49,152: "a scan of up to 50k points") over a
// 90° × 60° field of view, 0.3–8 m, ray-cast voxel by voxel against the true map (first occupied
// voxel); rays without a hit carve free space to 8 m. The camera flies a straight line across the
// map's middle at a fixed height (moved up out of obstacles), yawing ±45° around the line.
// Scenarios (what the vehicle's map holds before the flight):
// - explore/occupied: every voxel unknown, unknown = occupied (the default policy): the scans carve
//   free space and mark hits;
// - dynamic/occupied and dynamic/free: the true map with 40 false obstacle boxes (0.5–2 m) near
//   the line and 40 boxes of real obstacles removed; the scans correct it.
// Counters (milliseconds unless named): update_median, update_p99, update_max (the
// DistanceField::update call), scan_median (scan_changes: the rays' voxel walks), rebuild_median
// (DistanceField construction, 3 builds after the flight), speedup_median = rebuild / update
// median, speedup_p99 = rebuild / update p99, local_share (updates done locally, not as a full
// rebuild), changes_median (voxel changes per scan), field_bytes_per_known (grid byte + float per
// voxel of the bounding box over the known voxels after the flight), astar_bytes_per_known (adds
// GridSearch's traversability and components for one radius), astar_rebuild_ms (GridSearch
// rebuilding them after an update, which it does lazily on its next query), transformed_median
// and transformed_max (voxels the local transforms covered per scan, margins included).
// The campus map is looked up in $MAVNAV_SHARED_DATA, else ../shared/data; absent, it is skipped.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mavnav/core/random.hpp"
#include "mavnav/map/distance_field.hpp"
#include "mavnav/map/map_io.hpp"
#include "mavnav/map/scan_update.hpp"
#include "mavnav/plan/grid_search.hpp"

namespace {

using mavnav::map::DistanceField;
using mavnav::map::Index3;
using mavnav::map::UnknownPolicy;
using mavnav::map::VoxelChange;
using mavnav::map::VoxelGrid;
using mavnav::map::VoxelState;

constexpr int kColumns = 256;
constexpr int kRows = 192;
constexpr double kMinRange = 0.3;
constexpr double kMaxRange = 8.0;

std::filesystem::path map_path(const std::string& name) {
  if (name == "power_plant") {
    return std::filesystem::path(MAVNAV_SOURCE_DIR) / "data/euroc_power_plant_2015.bt";
  }
  if (const char* dir = std::getenv("MAVNAV_SHARED_DATA")) {
    return std::filesystem::path(dir) / "octomaps/fr_campus.bt";
  }
  return std::filesystem::path(MAVNAV_SHARED_DATA_DIR) / "octomaps/fr_campus.bt";
}

const VoxelGrid* truth_of(const std::string& name) {
  static std::map<std::string, std::unique_ptr<VoxelGrid>> cache;
  auto& slot = cache[name];
  if (!slot) {
    const auto path = map_path(name);
    if (!std::filesystem::exists(path)) return nullptr;
    slot = std::make_unique<VoxelGrid>(mavnav::map::load_map(path).grid);
  }
  return slot.get();
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * double(v.size()))) - (q > 0.0 ? 1 : 0);
  return v[std::min(i, v.size() - 1)];
}

bool occupied_at(const VoxelGrid& truth, const Eigen::Vector3d& p) {
  const Index3 v = truth.index_of(p);
  return truth.contains(v) && truth.state(v) == VoxelState::kOccupied;
}

// End points of one scan from `sensor`, yaw `yaw`, against the truth (voxel walk along each ray).
std::vector<Eigen::Vector3d> depth_scan(const VoxelGrid& truth, const Eigen::Vector3d& sensor,
                                        double yaw) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(kColumns * kRows);
  const double res = truth.resolution();
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kColumns; ++c) {
      const double az = yaw + (c / double(kColumns - 1) - 0.5) * (M_PI / 2);
      const double el = (r / double(kRows - 1) - 0.5) * (M_PI / 3);
      const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                std::sin(el));
      Eigen::Vector3d end = sensor + dir * (kMaxRange + 1.0);
      // Steps of a third of a voxel: fine enough for a simulated sensor.
      const Eigen::Vector3d u0 = (sensor - truth.origin()) / res;
      const Index3& n = truth.size();
      for (double t = kMinRange; t <= kMaxRange; t += res / 3.0) {
        const Eigen::Vector3d u = u0 + (t / res) * dir;
        if ((u.array() < 0.0).any()) continue;
        const Index3 v(static_cast<int>(u.x()), static_cast<int>(u.y()), static_cast<int>(u.z()));
        if (v.x() >= n.x() || v.y() >= n.y() || v.z() >= n.z()) continue;
        if (truth.state(v) == VoxelState::kOccupied) {
          end = sensor + t * dir;
          break;
        }
      }
      points.push_back(end);
    }
  }
  return points;
}

// Poses along the flight line: a → b at height z, moved up out of obstacles.
std::vector<std::pair<Eigen::Vector3d, double>> flight(const VoxelGrid& truth, int scans) {
  const Eigen::Vector3d lo = truth.bounds_min();
  const Eigen::Vector3d hi = truth.bounds_max();
  const Eigen::Vector3d a(lo.x() + 0.3 * (hi.x() - lo.x()), lo.y() + 0.4 * (hi.y() - lo.y()),
                          lo.z() + std::min(3.0, 0.3 * (hi.z() - lo.z())));
  const Eigen::Vector3d b(lo.x() + 0.7 * (hi.x() - lo.x()), lo.y() + 0.6 * (hi.y() - lo.y()),
                          a.z());
  const double heading = std::atan2(b.y() - a.y(), b.x() - a.x());
  std::vector<std::pair<Eigen::Vector3d, double>> poses;
  for (int i = 0; i < scans; ++i) {
    Eigen::Vector3d p = a + (b - a) * (i / double(std::max(1, scans - 1)));
    while (p.z() < hi.z() && occupied_at(truth, p)) p.z() += truth.resolution();
    poses.emplace_back(p, heading + (M_PI / 4) * std::sin(0.3 * i));
  }
  return poses;
}

VoxelGrid starting_map(const VoxelGrid& truth, bool explore,
                       const std::vector<std::pair<Eigen::Vector3d, double>>& poses) {
  if (explore) {
    return VoxelGrid(truth.size(), truth.resolution(), truth.origin(), VoxelState::kUnknown);
  }
  VoxelGrid grid = truth;
  mavnav::SplitMix64 rng(2015);
  for (int box = 0; box < 80; ++box) {
    const Eigen::Vector3d& near = poses[rng.integer(0, static_cast<int>(poses.size()) - 1)].first;
    const Eigen::Vector3d centre =
        near + Eigen::Vector3d(rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(-2, 2));
    const double half = rng.uniform(0.25, 1.0);
    const Index3 v0 = grid.index_of(centre - Eigen::Vector3d::Constant(half)).cwiseMax(0);
    const Index3 v1 = grid.index_of(centre + Eigen::Vector3d::Constant(half))
                          .cwiseMin(grid.size() - Index3::Ones());
    const bool add = box % 2 == 0;
    for (int z = v0.z(); z <= v1.z(); ++z) {
      for (int y = v0.y(); y <= v1.y(); ++y) {
        for (int x = v0.x(); x <= v1.x(); ++x) {
          const Index3 v(x, y, z);
          if (add && grid.state(v) == VoxelState::kFree) grid.set_state(v, VoxelState::kOccupied);
          if (!add && grid.state(v) == VoxelState::kOccupied) grid.set_state(v, VoxelState::kFree);
        }
      }
    }
  }
  return grid;
}

void flight_updates(benchmark::State& state, const std::string& map_name, bool explore,
                    UnknownPolicy policy, int scans) {
  const VoxelGrid* truth = truth_of(map_name);
  if (truth == nullptr) {
    state.SkipWithError(("map not found: " + map_path(map_name).string()).c_str());
    return;
  }
  for (auto _ : state) {
    const auto poses = flight(*truth, scans);
    VoxelGrid grid = starting_map(*truth, explore, poses);
    DistanceField field(grid, policy);
    std::vector<double> update_ms;
    std::vector<double> scan_ms;
    std::vector<double> changes;
    std::vector<double> transformed;
    int local = 0;
    for (const auto& [sensor, yaw] : poses) {
      const std::vector<Eigen::Vector3d> points = depth_scan(*truth, sensor, yaw);
      auto t0 = std::chrono::steady_clock::now();
      const std::vector<VoxelChange> batch = mavnav::map::scan_changes(grid, sensor, points);
      scan_ms.push_back(ms_since(t0));
      t0 = std::chrono::steady_clock::now();
      const mavnav::map::FieldUpdate report = field.update(grid, batch);
      update_ms.push_back(ms_since(t0));
      changes.push_back(double(batch.size()));
      transformed.push_back(double(report.transformed_voxels));
      if (!report.full_rebuild) ++local;
    }
    std::vector<double> rebuild_ms;
    for (int i = 0; i < 3; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      DistanceField rebuilt(grid, policy);
      benchmark::DoNotOptimize(rebuilt.centre_clearances().data());
      rebuild_ms.push_back(ms_since(t0));
    }
    // The planner's per-radius caches, rebuilt lazily after an update.
    mavnav::plan::GridSearch search(field);
    auto t0 = std::chrono::steady_clock::now();
    const auto& trav = search.traversability(0.5);
    const double astar_rebuild = ms_since(t0);
    const mavnav::map::VoxelCounts counts = grid.counts();
    const double known = double(counts.free + counts.occupied);
    const double field_bytes = double(grid.voxel_count()) * (1.0 + sizeof(float));
    const double astar_bytes =
        double(trav.traversable.size()) + double(trav.component.size()) * sizeof(std::int32_t);
    const double rebuild = quantile(rebuild_ms, 0.5);
    state.counters["update_median"] = quantile(update_ms, 0.5);
    state.counters["update_p99"] = quantile(update_ms, 0.99);
    state.counters["update_max"] = quantile(update_ms, 1.0);
    state.counters["scan_median"] = quantile(scan_ms, 0.5);
    state.counters["rebuild_median"] = rebuild;
    state.counters["speedup_median"] = rebuild / quantile(update_ms, 0.5);
    state.counters["speedup_p99"] = rebuild / quantile(update_ms, 0.99);
    state.counters["local_share"] = double(local) / double(poses.size());
    state.counters["changes_median"] = quantile(changes, 0.5);
    state.counters["changes_max"] = quantile(changes, 1.0);
    state.counters["transformed_median"] = quantile(transformed, 0.5);
    state.counters["transformed_max"] = quantile(transformed, 1.0);
    state.counters["known_voxels"] = known;
    state.counters["field_bytes_per_known"] = field_bytes / known;
    state.counters["astar_bytes_per_known"] = (field_bytes + astar_bytes) / known;
    state.counters["astar_rebuild_ms"] = astar_rebuild;
  }
}

// What a brick layout would hold: bricks of b³ voxels allocated where a voxel is known (free or
// occupied), each with a state byte and a float clearance per voxel plus a 16-byte hash entry,
// against the dense layout's 5 bytes per voxel of the bounding box. Counters: bytes per known
// voxel, dense and with bricks of 8³ and 16³, and the share of allocated brick voxels that are
// known.
void brick_occupancy(benchmark::State& state, const std::string& map_name) {
  const VoxelGrid* truth = truth_of(map_name);
  if (truth == nullptr) {
    state.SkipWithError(("map not found: " + map_path(map_name).string()).c_str());
    return;
  }
  for (auto _ : state) {
    const Index3& n = truth->size();
    const mavnav::map::VoxelCounts counts = truth->counts();
    const double known = double(counts.free + counts.occupied);
    state.counters["known_voxels"] = known;
    state.counters["dense_bytes_per_known"] = 5.0 * double(truth->voxel_count()) / known;
    for (const int b : {8, 16}) {
      const Index3 bricks = (n.array() + b - 1) / b;
      std::vector<std::uint8_t> used(
          static_cast<std::size_t>(std::int64_t{bricks.x()} * bricks.y() * bricks.z()), 0);
      for (int z = 0; z < n.z(); ++z) {
        for (int y = 0; y < n.y(); ++y) {
          for (int x = 0; x < n.x(); ++x) {
            if (truth->state(Index3(x, y, z)) == VoxelState::kUnknown) continue;
            used[static_cast<std::size_t>((std::int64_t{z / b} * bricks.y() + y / b) * bricks.x() +
                                          x / b)] = 1;
          }
        }
      }
      double allocated = 0.0;
      for (const std::uint8_t u : used) allocated += u;
      const double brick_voxels = double(b) * b * b;
      const std::string tag = std::to_string(b);
      state.counters["brick" + tag + "_bytes_per_known"] =
          allocated * (brick_voxels * 5.0 + 16.0) / known;
      state.counters["brick" + tag + "_known_share"] = known / (allocated * brick_voxels);
    }
  }
}

void register_all() {
  for (const char* map_name : {"power_plant", "fr_campus"}) {
    benchmark::RegisterBenchmark((std::string("bricks/") + map_name).c_str(),
                                 [=](benchmark::State& state) { brick_occupancy(state, map_name); })
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
  }
  struct Scenario {
    const char* name;
    bool explore;
    UnknownPolicy policy;
  };
  const Scenario scenarios[] = {{"explore/occupied", true, UnknownPolicy::kOccupied},
                                {"dynamic/occupied", false, UnknownPolicy::kOccupied},
                                {"dynamic/free", false, UnknownPolicy::kFree}};
  for (const char* map_name : {"power_plant", "fr_campus"}) {
    for (const Scenario& s : scenarios) {
      const int scans = std::string(map_name) == "power_plant" ? 60 : 40;
      benchmark::RegisterBenchmark((std::string("map_update/") + map_name + "/" + s.name).c_str(),
                                   [=](benchmark::State& state) {
                                     flight_updates(state, map_name, s.explore, s.policy, scans);
                                   })
          ->Iterations(1)
          ->Unit(benchmark::kMillisecond);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
