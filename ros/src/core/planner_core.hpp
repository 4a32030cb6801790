// The planner node's logic on the library side of the bridge: the map it holds, its settings (the
// CLI's `plan` options under ROS parameter names), and each query from a goal or the ~plan service
// turned into either a flyable route or a rejection with its reason.
//
// This header is the firewall between the two halves of ros/: ROS 1's generated message headers
// do not compile as C++20 (they use std::allocator<void>::rebind), and the library's headers need
// C++20. So ros/src/core/ is compiled as C++20 against the library and never sees ROS, ros/src/
// adapter/ and the nodes are compiled as C++17 against ROS and never see a library header; the
// headers of core/ use only the standard library and Eigen, and compile as either.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace mavnav::rosnode {

// Private parameters of mavnav_planner_node; names and defaults are `mavnav plan`'s.
struct PlannerSettings {
  std::string map;                   // ~map: .bt/.ot/.3dmap loaded at start-up (optional)
  std::string frame_id = "world";    // ~frame_id
  std::string planner = "astar";     // ~planner
  double radius_m = 0.5;             // ~radius
  std::string unknown = "occupied";  // ~unknown: occupied|free
  double budget_ms = 10'000.0;       // ~budget_ms
  double vmax_m_s = 2.0;             // ~vmax
  double amax_m_s2 = 2.0;            // ~amax
  std::string vehicle;               // ~vehicle: YAML, empty for the Firefly
  double rate_hz = 100.0;            // ~rate: trajectory sampling
  double resolution_m = 0.25;        // ~resolution of octomap_point_cloud_centers
  double cloud_padding_m = 1.0;      // ~cloud_padding: free margin around the cloud's box
  // ~task / ~mission: without ~map, plan in that Task 4 mission's world (its map, or for t4.1 and
  // t4.2 the empty world `mavnav fly` plans in).
  std::string task;
  std::string mission;
  // ~profile: how a goal becomes a trajectory. "plan": `mavnav plan`'s chain (plan, taut,
  // verify, minimum snap at ~vmax/~amax). "fly": the leg planner of `mavnav fly`
  // (pipeline::MavnavPipeline: radius policy, envelope profile on straight legs, terminal glide
  // onto the goal), so a flight over ROS flies what `mavnav fly` flies. The ~plan service always
  // uses "plan".
  std::string profile = "plan";
};

// One sample of a trajectory: what a position controller tracks (world frame, SI).
struct Setpoint {
  double time_s = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
};

struct QueryOutcome {
  bool ok = false;     // a verified path and a trajectory within the limits
  std::string reason;  // why not (empty when ok)
  std::string status;  // the ~status JSON: pipeline::to_json(route) + "query", or a rejection
  std::vector<Eigen::Vector3d> waypoints;  // the verified path (when the plan is ok)
  std::vector<Setpoint> setpoints;         // the trajectory sampled at ~rate (when ok)
};

class PlannerCore {
 public:
  // Checks the settings (throws mavnav::Error(kBadInput) naming the ~parameter, or what
  // load_vehicle throws for ~vehicle) and loads ~map (or the world of ~task / ~mission) when it is
  // set (throws what load_map throws).
  explicit PlannerCore(PlannerSettings settings);
  ~PlannerCore();
  PlannerCore(const PlannerCore&) = delete;
  PlannerCore& operator=(const PlannerCore&) = delete;

  [[nodiscard]] const PlannerSettings& settings() const;
  [[nodiscard]] bool has_map() const;
  [[nodiscard]] std::string map_source() const;

  // Replaces the map by the grid of occupied voxel centres `points` (OctoMap's lattice at
  // ~resolution, free elsewhere in their box padded by ~cloud_padding). Returns the problem, or ""
  // when the map was replaced; on a problem the old map stays.
  std::string set_map_from_points(const std::vector<Eigen::Vector3d>& points);

  // Centres of the occupied voxels (grid order, at most max_count) and the voxel size.
  [[nodiscard]] std::vector<Eigen::Vector3d> occupied_centres(std::size_t max_count,
                                                              bool* truncated) const;
  [[nodiscard]] double resolution() const;

  // Plans start → goal with pipeline::plan_route. `problem`: a failed message check (rejected
  // with it); `snap_m`: how far a blocked goal may move. Never throws.
  QueryOutcome plan(const std::string& query, const std::string& problem,
                    const Eigen::Vector3d& start, const Eigen::Vector3d& goal, double snap_m = 0.0);
  // A goal to fly to: plan() under ~profile "plan", the flight leg planner under "fly". Never
  // throws.
  QueryOutcome plan_goal(const std::string& problem, const Eigen::Vector3d& start,
                         const Eigen::Vector3d& goal);

  // `status` (a ~status JSON object) with the number `key`: `value` added.
  [[nodiscard]] static std::string with_number(const std::string& status, const std::string& key,
                                               double value);

  // The ~status JSON of a query rejected before planning.
  [[nodiscard]] static std::string rejection_status(const std::string& query,
                                                    const std::string& reason);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mavnav::rosnode
