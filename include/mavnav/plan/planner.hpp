// Planning: one interface for every planner that takes the MAV from a start to a goal point.
//
// A query names start and goal (world frame, metres), the safety radius r (m) every point of the
// returned path must keep from blocked space, the unknown-space policy (which must be the one the
// distance field was built with) and a budget (wall time and/or node expansions). The answer is a
// status — ok, no_path, budget_exhausted or invalid_query, each non-ok one with a reason in words —
// and, when ok, waypoints from exactly the given start to exactly the given goal, the path length,
// a lower bound on its minimum clearance, and search statistics. No planner loops without bound,
// and none returns a path it has not checked with the distance field's swept-sphere test.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mavnav/map/distance_field.hpp"

namespace mavnav::plan {

enum class PlanStatus { kOk, kNoPath, kBudgetExhausted, kInvalidQuery };
const char* to_string(PlanStatus status);

struct Budget {
  double time_ms = 10'000.0;  // wall time for the search
  std::int64_t max_expansions = std::numeric_limits<std::int64_t>::max();  // deterministic limit
};

struct PlanRequest {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  double radius_m = 0.5;
  map::UnknownPolicy unknown = map::UnknownPolicy::kOccupied;
  Budget budget;
  // When > 0, a start or goal that is not traversable is moved to the nearest traversable voxel
  // centre within this distance (the path still begins and ends at the given points).
  double snap_distance_m = 0.0;
  // Seed of the randomised planners (the OMPL samplers); the grid planners ignore it.
  std::uint64_t seed = 1;
};

struct PlanStats {
  std::int64_t expanded = 0;
  double plan_ms = 0.0;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kInvalidQuery;
  std::string reason;  // empty when ok
  std::vector<Eigen::Vector3d> waypoints;
  double length_m = 0.0;
  double min_clearance_m = 0.0;
  PlanStats stats;
};

class Planner {
 public:
  virtual ~Planner() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  virtual PlanResult plan(const PlanRequest& request) = 0;
};

// Named tuning parameters of a planner (e.g. a sampler's range); the grid planners take none.
using PlannerParams = std::map<std::string, double>;

// The planners this build offers, by name ("astar", …).
std::vector<std::string> planner_names();
// A planner over `field` (which must outlive it); nullptr for an unknown name. Planners keep
// their search workspace between queries, so reuse one for many queries on the same map.
// Throws mavnav::Error(kBadInput) naming a parameter the planner does not take.
std::unique_ptr<Planner> make_planner(const std::string& name, const map::DistanceField& field,
                                      const PlannerParams& params = {});

// Length of a polyline (m).
double path_length(const std::vector<Eigen::Vector3d>& waypoints);

// A lower bound on the clearance of a path whose segments were each proven clear at `radius_m`:
// the field's cell-walk bound per segment, raised to the radius where segment_clear proves it
// (the walk's bound is the looser of the two).
double proven_min_clearance(const map::DistanceField& field,
                            const std::vector<Eigen::Vector3d>& waypoints, double radius_m);

}  // namespace mavnav::plan
