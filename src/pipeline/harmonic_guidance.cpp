#include "mavnav/pipeline/harmonic_guidance.hpp"

#include "mavnav/core/error.hpp"
#include "mavnav/plan/harmonic.hpp"

namespace mavnav::pipeline {

map::VoxelGrid coarsen_blocking(const map::VoxelGrid& grid, int factor, map::UnknownPolicy policy) {
  if (factor < 1) throw Error(ErrorKind::kBadInput, "coarsen: the factor must be >= 1");
  const map::Index3 fine = grid.size();
  const map::Index3 size = (fine.array() + factor - 1) / factor;
  map::VoxelGrid coarse(size, grid.resolution() * factor, grid.origin(), map::VoxelState::kFree);
  for (int z = 0; z < fine.z(); ++z) {
    for (int y = 0; y < fine.y(); ++y) {
      for (int x = 0; x < fine.x(); ++x) {
        if (map::VoxelGrid::blocks(grid.state(map::Index3(x, y, z)), policy)) {
          coarse.set_state(map::Index3(x / factor, y / factor, z / factor),
                           map::VoxelState::kOccupied);
        }
      }
    }
  }
  // A coarse voxel reaching past the fine grid covers space the map does not know: blocked.
  for (int z = 0; z < size.z(); ++z) {
    for (int y = 0; y < size.y(); ++y) {
      for (int x = 0; x < size.x(); ++x) {
        const map::Index3 v(x, y, z);
        if (((v.array() + 1) * factor > fine.array()).any()) {
          coarse.set_state(v, map::VoxelState::kOccupied);
        }
      }
    }
  }
  return coarse;
}

HarmonicGuidance::HarmonicGuidance(const sim::Mission& mission, const map::DistanceField& planning,
                                   const HarmonicGuidanceOptions& options) {
  coarse_ = std::make_unique<map::VoxelGrid>(
      coarsen_blocking(planning.grid(), options.coarsening, planning.policy()));
  field_ = std::make_unique<map::DistanceField>(*coarse_, map::UnknownPolicy::kOccupied);
  plan::HarmonicSettings settings;
  settings.tolerance = options.tolerance;
  settings.margin_fraction = options.margin_fraction;
  settings.streamline = false;
  settings.cached_solutions = std::max<int>(1, static_cast<int>(mission.waypoints.size()));
  planner_ = std::make_unique<plan::HarmonicPlanner>(*field_, settings);
  const map::VoxelGrid& grid = *coarse_;
  const auto free_voxel = [&](const map::Index3& v) {
    return grid.contains(v) && grid.state(v) == map::VoxelState::kFree;
  };
  Eigen::Vector3d from = mission.start_position;
  {  // a ground start stands in the floor's coarse voxel: the first free one above it
    map::Index3 v = grid.index_of(from);
    while (grid.contains(v) && !free_voxel(v)) ++v.z();
    if (free_voxel(v)) from = grid.centre(v);
  }
  for (const sim::MissionWaypoint& waypoint : mission.waypoints) {
    LegField leg;
    goals_.push_back(waypoint.position);
    plan::PlanRequest request;
    request.start = from;
    request.goal = waypoint.position;
    request.radius_m = 0.0;
    request.budget.max_expansions = options.max_updates_per_leg;
    request.budget.time_ms = options.backstop_ms;
    const plan::PlanResult result = planner_->plan(request);
    const map::Index3 goal_voxel = grid.index_of(waypoint.position);
    leg.solved = grid.contains(goal_voxel) && planner_->psi(goal_voxel, 0.0, goal_voxel) > 0.0;
    if (!leg.solved) leg.reason = result.reason.empty() ? "no field" : result.reason;
    leg.sweeps = planner_->last_report().sweeps;
    leg.solved_voxels = planner_->last_report().solved_voxels;
    leg.solve_ms = planner_->last_report().solve_ms;
    legs_.push_back(leg);
    from = waypoint.position;
  }
}

HarmonicGuidance::~HarmonicGuidance() = default;

std::optional<Eigen::Vector3d> HarmonicGuidance::direction(int waypoint,
                                                           const Eigen::Vector3d& p) const {
  if (waypoint < 0 || static_cast<std::size_t>(waypoint) >= goals_.size() ||
      !legs_[static_cast<std::size_t>(waypoint)].solved) {
    return std::nullopt;
  }
  return planner_->ascent_direction(goals_[static_cast<std::size_t>(waypoint)], 0.0, p);
}

}  // namespace mavnav::pipeline
