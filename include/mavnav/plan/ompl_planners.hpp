// Sampling-based planners from OMPL 1.5 (Debian's libompl-dev) behind mavnav's Planner interface:
// `ompl-rrtconnect` (first solution, then OMPL's path simplifier), `ompl-rrtstar`,
// `ompl-informedrrtstar` and `ompl-bitstar` (asymptotically optimal for path length: they use the
// whole budget and return the best path found).
//
// They search the continuous map box (world frame, metres), not the voxel lattice, so their paths
// are not tied to 45° turns or voxel centres. Everything safety-relevant is ours, not OMPL's:
// a state is valid when its clearance on the distance field is ≥ r (> 0 for r = 0), a motion is
// valid when DistanceField::segment_clear(a, b, r) proves it (OMPL's discrete interpolation
// checks are never used, so the space's longest-valid-segment setting does not matter), and the
// returned polyline is checked segment by segment once more before it is returned.
//
// Query handling is the grid planners' (GridSearch::prepare): the same invalid_query reasons,
// the same snap_distance_m rule, the unknown policy must be the field's, and start and goal in
// different connected components of the traversable voxels at r are `no_path` at once, without
// sampling. (So a passage no voxel centre fits through counts as closed here too.) A start or goal
// the sampler cannot use itself (clearance < r at the point although its voxel is traversable, or
// a snapped endpoint) is joined to its resolved voxel centre by the segment prepare() accepted.
//
// Budget and determinism. `budget.time_ms` is wall time for the sampling (after the per-radius
// preparation); `budget.max_expansions` caps the number of states drawn from the samplers, which
// is also what `stats.expanded` reports. Every random number comes from a SplitMix64 stream
// seeded with `PlanRequest::seed` (our own uniform and informed samplers, and the local seeds of
// the planner's and simplifier's OMPL RNGs, which are reset per query): with a sample budget that
// ends the search before the time budget, the same query and seed give bit-identical waypoints in
// any process and any number of concurrent planners. When the time budget ends the search, the
// result depends on machine speed and load. OMPL's global RNG seed is never touched.
//
// Statuses: `ok` only for an exact solution (approximate ones are not solutions);
// `budget_exhausted` when the budget ended before one was found. Installing the planners silences
// OMPL's console output for the whole process (the library never prints). One planner object per
// thread; separate objects may plan concurrently.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "mavnav/plan/grid_search.hpp"
#include "mavnav/plan/planner.hpp"

namespace mavnav::plan {

enum class OmplAlgorithm { kRrtConnect, kRrtStar, kInformedRrtStar, kBitStar };
// "ompl-rrtconnect", "ompl-rrtstar", "ompl-informedrrtstar", "ompl-bitstar".
const char* to_string(OmplAlgorithm algorithm);
std::optional<OmplAlgorithm> parse_ompl_algorithm(const std::string& name);
std::vector<std::string> ompl_planner_names();

// Tuning. Names accepted in PlannerParams (make_planner) per algorithm:
//   ompl-rrtconnect:            range_m, simplify_ms
//   ompl-rrtstar, -informed…:   range_m, goal_bias, rewire_factor
//   ompl-bitstar:               samples_per_batch, rewire_factor
struct OmplSettings {
  double range_m = 0.0;        // longest tree edge (m); 0: OMPL's default, 20 % of the box diagonal
  double goal_bias = 0.05;     // probability of sampling the goal (RRT*, Informed RRT*)
  double rewire_factor = 1.1;  // scales the RRT*/BIT* rewiring radius or k
  int samples_per_batch = 100;  // BIT*
  // Wall-time cap on RRT-Connect's simplification (rounds of reduceVertices + shortcutPath +
  // collapseCloseVertices, at most 5, stopped early when a round gains nothing). Hitting it makes
  // the result time-dependent; the default is far above what the rounds take on our maps.
  double simplify_ms = 1000.0;
};
// Settings from named parameters; throws mavnav::Error(kBadInput) naming a parameter the
// algorithm does not take or a value out of range.
OmplSettings ompl_settings(OmplAlgorithm algorithm, const PlannerParams& params);

class OmplPlanner : public Planner {
 public:
  // `field` must outlive the planner.
  OmplPlanner(const map::DistanceField& field, OmplAlgorithm algorithm,
              const OmplSettings& settings = {});
  [[nodiscard]] std::string name() const override { return to_string(algorithm_); }
  PlanResult plan(const PlanRequest& request) override;

 private:
  GridSearch grid_search_;  // query validation, snapping and the cached components
  OmplAlgorithm algorithm_;
  OmplSettings settings_;
};

}  // namespace mavnav::plan
