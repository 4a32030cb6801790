// The hook through which a flight without a prior map closes its loop: run_mission hands every
// depth-camera frame to a ScanListener (MissionConfig::scan_listener), which maps, re-checks the
// current leg and may return a replacement that the vehicle flies from that moment on. The
// listener lives in a higher layer (pipeline::LiveMapPipeline); sim only calls it.
#pragma once

#include <optional>

#include "mavnav/sim/depth_camera.hpp"
#include "mavnav/sim/mission.hpp"

namespace mavnav::sim {

class ScanListener {
 public:
  virtual ~ScanListener() = default;
  // `active_waypoint` is −1 during the settle phase (take-off); a returned leg is ignored then.
  // `goal` is the active waypoint's position (undefined when none is active).
  virtual std::optional<Leg> on_scan(const DepthScan& scan, const RigidBodyState& estimate,
                                     int active_waypoint, const Eigen::Vector3d& goal) = 0;
  // Whether the camera should take the next frame (asked at its rate): a vehicle at rest with
  // nothing left to fly sees nothing new, and ray casting is the simulation's dearest part.
  virtual bool wants_frame(const RigidBodyState& /*estimate*/, int /*active_waypoint*/) {
    return true;
  }
  // The camera's directions, for mappers that need the rays (set once before the first frame).
  virtual void set_camera(const DepthCamera& camera) = 0;
};

}  // namespace mavnav::sim
