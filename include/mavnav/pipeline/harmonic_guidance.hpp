// The harmonic safeguard (issue 23): for every leg of a mission, the harmonic potential of the
// leg's goal (plan::HarmonicPlanner's ψ), whose ascent direction replaces the report's local
// repulsion ∇clearance in sim::SafeguardOptions::field_direction (`fly --potential-field
// harmonic`). ψ has no local maximum but the goal, so the push never traps the vehicle in a
// pocket; near a wall ∇ψ points away from it, elsewhere along the streamline toward the goal.
//
// The field is solved on a coarsened copy of the planning map (a coarse voxel is blocked when any
// of its fine voxels blocks): Gauss–Seidel needs ~L² sweeps on a window L voxels wide, and at the
// power plant's 0.25 m no t4.3 leg converged within 57 s (docs/benchmarks.md). Each leg's window
// spans the previous waypoint (the start for the first leg, raised to the first free coarse voxel
// of its column) and the goal; outside it, or where no solve converged, the hook answers nullopt
// and the safeguard falls back to ∇clearance. Budgets are counted (voxel updates), so flights stay
// bit-identical; the time budget is a backstop only.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mavnav/map/distance_field.hpp"
#include "mavnav/map/voxel_grid.hpp"
#include "mavnav/sim/mission.hpp"

namespace mavnav::plan {
class HarmonicPlanner;
}

namespace mavnav::pipeline {

struct HarmonicGuidanceOptions {
  int coarsening = 2;            // coarse voxel = coarsening³ fine voxels (≥ 1)
  double tolerance = 1e-4;       // HarmonicSettings::tolerance
  double margin_fraction = 0.5;  // HarmonicSettings::margin_fraction (the vehicle leaves the
                                 // straight box of a leg when its path detours)
  std::int64_t max_updates_per_leg = 2'000'000'000;  // counted budget of each leg's solve
  double backstop_ms = 300'000.0;                    // wall-time backstop of each leg's solve
};

class HarmonicGuidance {
 public:
  // Solves one field per waypoint of `mission` on `planning` (which must outlive this object).
  // Never throws for an unsolvable leg: legs() says what happened.
  HarmonicGuidance(const sim::Mission& mission, const map::DistanceField& planning,
                   const HarmonicGuidanceOptions& options = {});
  ~HarmonicGuidance();
  HarmonicGuidance(const HarmonicGuidance&) = delete;
  HarmonicGuidance& operator=(const HarmonicGuidance&) = delete;

  // The unit ascent direction of waypoint `waypoint`'s field at p; nullopt where there is none.
  // Thread-safe (reads only).
  [[nodiscard]] std::optional<Eigen::Vector3d> direction(int waypoint,
                                                         const Eigen::Vector3d& p) const;

  struct LegField {
    bool solved = false;
    std::string reason;  // why not, when not solved
    std::int64_t sweeps = 0;
    std::int64_t solved_voxels = 0;
    double solve_ms = 0.0;
  };
  [[nodiscard]] const std::vector<LegField>& legs() const { return legs_; }
  [[nodiscard]] const map::VoxelGrid& coarse_grid() const { return *coarse_; }

 private:
  std::unique_ptr<map::VoxelGrid> coarse_;
  std::unique_ptr<map::DistanceField> field_;
  std::unique_ptr<plan::HarmonicPlanner> planner_;
  std::vector<Eigen::Vector3d> goals_;
  std::vector<LegField> legs_;
};

// The grid coarsened by `factor` (≥ 1): same origin, ⌈size / factor⌉ voxels, a coarse voxel
// occupied when any of its fine voxels blocks under `policy` or lies outside the grid, else free.
map::VoxelGrid coarsen_blocking(const map::VoxelGrid& grid, int factor, map::UnknownPolicy policy);

}  // namespace mavnav::pipeline
