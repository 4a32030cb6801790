// Distance-field build: mavnav's exact cube-distance EDT against dynamicEDT3D (OctoMap's brushfire
// EDT, Lau et al.) on the same occupancy grid, in one run. Exactness of each is measured against a
// brute-force reference on sampled voxels (each against its own definition: ours is the distance
// from a voxel centre to the nearest blocked cube, dynamicEDT3D's from centre to nearest centre).
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mavnav/map/distance_field.hpp"
#include "mavnav/map/generate.hpp"
#include "mavnav/map/map_io.hpp"

#ifdef MAVNAV_HAVE_DYNAMICEDT3D
#include <dynamicEDT3D/dynamicEDT3D.h>
#endif

namespace {

using mavnav::map::Index3;
using mavnav::map::UnknownPolicy;
using mavnav::map::VoxelGrid;

const VoxelGrid* load_cached(const std::string& relative) {
  static std::map<std::string, std::unique_ptr<VoxelGrid>> cache;
  auto& slot = cache[relative];
  if (!slot) {
    const std::filesystem::path path = std::filesystem::path(MAVNAV_SHARED_DATA_DIR) / relative;
    if (!std::filesystem::exists(path)) return nullptr;
    slot = std::make_unique<VoxelGrid>(mavnav::map::load_map(path).grid);
  }
  return slot.get();
}

// Brute-force references on a deterministic sample of voxels.
struct Exactness {
  double ours_max_error_m = 0.0;
  double theirs_max_error_m = 0.0;
};

Exactness measure_exactness(const VoxelGrid& grid, const mavnav::map::DistanceField& ours,
                            const std::vector<float>* theirs_cells, double cap_cells) {
  std::vector<Index3> blocked;
  for (std::int64_t i = 0; i < grid.voxel_count(); ++i) {
    if (grid.blocked(i, UnknownPolicy::kOccupied)) blocked.push_back(grid.index_from_linear(i));
  }
  mavnav::map::SplitMix64 rng(42);
  Exactness e;
  const double res = grid.resolution();
  for (int s = 0; s < 200; ++s) {
    const Index3 v(rng.integer(0, grid.size().x() - 1), rng.integer(0, grid.size().y() - 1),
                   rng.integer(0, grid.size().z() - 1));
    double cube = std::numeric_limits<double>::infinity();
    double centre = std::numeric_limits<double>::infinity();
    for (const Index3& b : blocked) {
      const Eigen::Vector3d d = (v - b).cast<double>().cwiseAbs();
      centre = std::min(centre, d.norm());
      cube = std::min(cube, (d.array() - 0.5).max(0.0).matrix().norm());
    }
    // The grid's outside counts as blocked for our field (unknown = occupied).
    for (int a = 0; a < 3; ++a) {
      cube = std::min({cube, v[a] + 0.5, grid.size()[a] - v[a] - 0.5});
    }
    e.ours_max_error_m =
        std::max(e.ours_max_error_m, std::abs(ours.centre_clearance(v) - cube * res));
    if (theirs_cells != nullptr) {
      const double expected = std::min(centre, cap_cells);
      const double got = (*theirs_cells)[grid.linear_index(v)];
      e.theirs_max_error_m = std::max(e.theirs_max_error_m, std::abs(got - expected) * res);
    }
  }
  return e;
}

void BM_MavnavEdt(benchmark::State& state, const std::string& relative) {
  const VoxelGrid* grid = load_cached(relative);
  if (grid == nullptr) {
    state.SkipWithError("map not found in ../shared/data");
    return;
  }
  std::unique_ptr<mavnav::map::DistanceField> field;
  for (auto _ : state) {
    field = std::make_unique<mavnav::map::DistanceField>(*grid, UnknownPolicy::kOccupied);
    benchmark::DoNotOptimize(field->centre_clearances().data());
  }
  state.counters["voxels"] = double(grid->voxel_count());
  state.counters["Mvoxels/s"] = benchmark::Counter(double(grid->voxel_count()) * 1e-6,
                                                   benchmark::Counter::kIsIterationInvariantRate);
  if (grid->voxel_count() <= 10'000'000) {
    state.counters["max_err_m"] = measure_exactness(*grid, *field, nullptr, 0).ours_max_error_m;
  }
}

#ifdef MAVNAV_HAVE_DYNAMICEDT3D
void BM_DynamicEdt3d(benchmark::State& state, const std::string& relative, double max_dist_m) {
  const VoxelGrid* grid = load_cached(relative);
  if (grid == nullptr) {
    state.SkipWithError("map not found in ../shared/data");
    return;
  }
  const Index3 n = grid->size();
  const double res = grid->resolution();
  const int max_cells = static_cast<int>(std::ceil(max_dist_m / res));
  std::vector<float> cells;
  for (auto _ : state) {
    DynamicEDT3D edt(max_cells * max_cells);
    edt.initializeEmpty(n.x(), n.y(), n.z(), true);
    for (std::int64_t i = 0; i < grid->voxel_count(); ++i) {
      if (grid->blocked(i, UnknownPolicy::kOccupied)) {
        const Index3 v = grid->index_from_linear(i);
        edt.occupyCell(v.x(), v.y(), v.z());
      }
    }
    edt.update(true);
    state.PauseTiming();
    if (cells.empty() && grid->voxel_count() <= 10'000'000) {
      cells.resize(static_cast<std::size_t>(grid->voxel_count()));
      for (std::int64_t i = 0; i < grid->voxel_count(); ++i) {
        const Index3 v = grid->index_from_linear(i);
        cells[i] = edt.getDistance(v.x(), v.y(), v.z());
      }
    }
    state.ResumeTiming();
  }
  state.counters["max_dist_m"] = max_dist_m;
  if (!cells.empty()) {
    // Exactness of dynamicEDT3D against its own definition (centre to centre, capped).
    const mavnav::map::DistanceField ours(*grid, UnknownPolicy::kOccupied);
    state.counters["max_err_m"] =
        measure_exactness(*grid, ours, &cells, max_cells).theirs_max_error_m;
  }
}
#endif

void register_all() {
  for (const std::string map : {"octomaps/euroc_power_plant_2015.bt", "octomaps/fr_campus.bt"}) {
    benchmark::RegisterBenchmark(("mavnav_edt/" + map).c_str(), BM_MavnavEdt, map)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->MinTime(1.0);
#ifdef MAVNAV_HAVE_DYNAMICEDT3D
    for (const double max_dist : {2.0, 4.0}) {
      benchmark::RegisterBenchmark(
          ("dynamicEDT3D/" + map + "/max" + std::to_string(int(max_dist)) + "m").c_str(),
          BM_DynamicEdt3d, map, max_dist)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime()
          ->Iterations(map.find("campus") != std::string::npos ? 1 : 3);
    }
#endif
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
