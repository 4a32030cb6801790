// Flying without a prior map: the on-board loop that maps each depth frame (map::LiveMap), keeps
// the flown trajectory valid against what has been seen, and replans when it is not.
//
// Planning is optimistic: unknown space counts as free (UnknownPolicy::kFree on the live map), but
// never known-occupied space or the radius around it. The distance field is rebuilt over a local
// window (the box of vehicle and goal plus a margin; the whole grid when that fails) at each
// replan — not per frame: between replans every frame only re-checks the remaining trajectory
// against the voxels that frame newly found occupied (exact point-to-cube distances), which is
// what the field would have said about them. A trajectory is invalidated when one of them comes
// within the re-check radius of what is left of it; the replacement starts from the estimate.
//
// The stopping-distance rule: the trajectory is flown on a governed clock whose speed keeps
// v ≤ √(2·a_brake·d), d the length of the path ahead that is known free (its centre voxel and the
// six face neighbours observed free) minus a margin, so a wall seen late is stopped for inside
// known free space. Yaw follows the direction of travel so the camera looks where the vehicle goes.
// Deterministic: nothing depends on wall time (latencies are measured and reported only).
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mavnav/map/live_map.hpp"
#include "mavnav/pipeline/flight.hpp"
#include "mavnav/pipeline/pipelines.hpp"
#include "mavnav/sim/scan_listener.hpp"

namespace mavnav::pipeline {

struct LiveFlightOptions {
  PipelineOptions pipeline;        // the planner and trajectory of each (re)plan
  double braking_m_s2 = 3.0;       // a_brake of the stopping-distance rule
  double stop_margin_m = 0.3;      // kept between the reference and the edge of known free space
  double speed_up_m_s2 = 3.0;      // how fast the governed clock may give speed back
  double recheck_radius_m = 0.45;  // newly occupied voxel closer than this → replan
  double window_margin_m = 8.0;    // field window: box of vehicle and goal plus this
  double sample_dt_s = 0.05;       // trajectory samples for the re-check and the known distance
  int retry_every_scans = 10;      // without a plan: try again every so many frames
  double look_ahead_m = 1.5;       // yaw towards the path this far ahead
  // fly_without_prior_map caps FlightOptions' trajectory limits (and the one-segment legs' speed)
  // at these: every replan starts by braking, and the camera must keep up.
  double max_speed_m_s = 6.0;
  double max_acceleration_m_s2 = 4.0;
};

struct LatencyStats {
  int count = 0;
  double median_ms = 0.0;
  double p99_ms = 0.0;
  double max_ms = 0.0;
};
LatencyStats latency_stats(std::vector<double> samples_ms);

struct LiveFlightStats {
  std::int64_t scans_integrated = 0;
  std::array<std::int64_t, map::kScanSkipReasons> scans_skipped{};
  int replans = 0;            // plans after the first of each leg
  int invalidations = 0;      // trajectories a newly seen obstacle invalidated
  int plan_failures = 0;      // (re)plans that found nothing (the vehicle holds and retries)
  int whole_grid_fields = 0;  // replans whose window failed and that used the whole grid
  std::int64_t known_voxels = 0;
  // Wall times (ms), reported only: per integrated frame, and per replan.
  std::vector<double> integration_ms;
  std::vector<double> check_ms;
  std::vector<double> field_ms;
  std::vector<double> planning_ms;
  std::vector<double> replan_total_ms;  // frame in → new trajectory out
  std::vector<double> field_voxels;
  [[nodiscard]] std::string to_json() const;
};

class LiveMapPipeline : public sim::LegPlanner, public sim::ScanListener {
 public:
  // The live map takes the geometry of `world_like` (size, resolution, origin), all unknown.
  LiveMapPipeline(const map::VoxelGrid& world_like, LiveFlightOptions options);
  std::optional<sim::Leg> plan_leg(const Eigen::Vector3d& from_estimate, const Eigen::Vector3d& to,
                                   double t_now_s) override;
  [[nodiscard]] std::string outcome() const override { return outcome_; }
  std::optional<sim::Leg> on_scan(const sim::DepthScan& scan, const sim::RigidBodyState& estimate,
                                  int active_waypoint, const Eigen::Vector3d& goal) override;
  void set_camera(const sim::DepthCamera& camera) override;
  // No frame while the vehicle rests where the last one was taken with nothing left to fly.
  bool wants_frame(const sim::RigidBodyState& estimate, int active_waypoint) override;
  // The positions of the trajectory being flown (samples every sample_dt_s), empty when none.
  [[nodiscard]] std::vector<Eigen::Vector3d> planned_positions() const;

  [[nodiscard]] const map::LiveMap& live_map() const { return map_; }
  [[nodiscard]] LiveFlightStats stats() const;

  struct Governed;  // a trajectory on the governed clock (live_flight.cpp)

 private:
  std::optional<sim::Leg> replan(const Eigen::Vector3d& from, double yaw_rad, double t_s);
  std::optional<sim::Leg> hold_here(const Eigen::Vector3d& at, double yaw_rad);
  [[nodiscard]] bool known_free(const Eigen::Vector3d& p, const Eigen::Vector3d& vehicle) const;
  void update_known_distance(const Eigen::Vector3d& vehicle);

  LiveFlightOptions options_;
  map::LiveMap map_;
  std::vector<Eigen::Vector3d> directions_;
  double min_range_m_ = 0.0;
  double max_range_m_ = 0.0;
  std::shared_ptr<Governed> current_;
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();
  int active_ = -1;
  sim::RigidBodyState last_frame_;
  bool has_frame_ = false;
  int scans_since_attempt_ = 0;
  std::string outcome_;
  LiveFlightStats stats_;
};

// The mission flown by `mavnav` on a LiveMapPipeline: the planner sees only what the camera has
// seen; the judge (collisions, clearance, score) and the camera's rays use the true map. The
// emergency stop is off (it reads the true map). Flight::live_map_json carries the figures.
// `camera` replaces the vehicle's depth camera (tests fly a coarser one). Throws
// mavnav::Error(kBadInput) for another pipeline or a mission without a map.
Flight fly_without_prior_map(const sim::Mission& mission, const MissionWorld& world,
                             const FlightOptions& options,
                             const DepthCameraParams* camera = nullptr);

}  // namespace mavnav::pipeline
