// The planner registry and helpers shared by every planner.
#include "mavnav/plan/planner.hpp"

#include <algorithm>
#include <limits>

#include "mavnav/core/error.hpp"
#include "mavnav/path/simplify.hpp"

#include "mavnav/plan/classic.hpp"
#include "mavnav/plan/grid_search.hpp"
#include "mavnav/plan/harmonic.hpp"
#include "mavnav/plan/jps.hpp"
#ifdef MAVNAV_HAVE_OMPL
#include "mavnav/plan/ompl_planners.hpp"
#endif
#include "mavnav/plan/theta.hpp"

namespace mavnav::plan {

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kNoPath:
      return "no_path";
    case PlanStatus::kBudgetExhausted:
      return "budget_exhausted";
    case PlanStatus::kInvalidQuery:
      return "invalid_query";
  }
  return "?";
}

double path_length(const std::vector<Eigen::Vector3d>& waypoints) {
  return path::length(waypoints);
}

double proven_min_clearance(const map::DistanceField& field,
                            const std::vector<Eigen::Vector3d>& waypoints, double radius_m) {
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < waypoints.size(); ++i) {
    double bound = field.segment_min_clearance(waypoints[i - 1], waypoints[i]);
    if (bound < radius_m && field.segment_clear(waypoints[i - 1], waypoints[i], radius_m)) {
      bound = radius_m;
    }
    lowest = std::min(lowest, bound);
  }
  return lowest;
}

std::vector<std::string> planner_names() {
  std::vector<std::string> names = {"astar", "jps", "theta", "classic", "harmonic"};
#ifdef MAVNAV_HAVE_OMPL
  for (auto& name : ompl_planner_names()) names.push_back(std::move(name));
#endif
  return names;
}

std::unique_ptr<Planner> make_planner(const std::string& name, const map::DistanceField& field,
                                      const PlannerParams& params) {
  const auto names = planner_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) return nullptr;
#ifdef MAVNAV_HAVE_OMPL
  if (const std::optional<OmplAlgorithm> algorithm = parse_ompl_algorithm(name)) {
    return std::make_unique<OmplPlanner>(field, *algorithm, ompl_settings(*algorithm, params));
  }
#endif
  if (!params.empty()) {
    throw Error(ErrorKind::kBadInput,
                "planner '" + name + "' takes no parameter '" + params.begin()->first + "'");
  }
  if (name == "astar") return std::make_unique<GridSearch>(field);
  if (name == "jps") return std::make_unique<JumpPointSearch>(field);
  if (name == "theta") return std::make_unique<LazyThetaStar>(field);
  if (name == "classic") return std::make_unique<ClassicPlanner>(field);
  if (name == "harmonic") return std::make_unique<HarmonicPlanner>(field);
  return nullptr;
}

}  // namespace mavnav::plan
