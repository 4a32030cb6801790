// The simulator node's side of the bridge (C++17-clean, see planner_core.hpp): the task's vehicle
// (sim::VehicleSim: Firefly physics, IMU, pose sensors with their noise and failures, estimator
// and position controller, configured as `mavnav fly` flies the mavnav pipeline) with the
// reference it tracks — a trajectory received over a topic, or a minimum-jerk line to a pose.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/planner_core.hpp"
#include "core/task_core.hpp"

namespace mavnav::rosnode {

class SimCore {
 public:
  // `task` (t4.1|t4.2|t4.3) or the mission YAML `mission_file` when set. Throws mavnav::Error on
  // a bad task, mission or map.
  SimCore(const std::string& task, const std::string& mission_file, std::uint64_t seed);
  ~SimCore();
  SimCore(const SimCore&) = delete;
  SimCore& operator=(const SimCore&) = delete;

  // Tracks `setpoints` (times from `start_s`, simulated): linear interpolation between them, the
  // first before, the last after. Replaces the current reference.
  void track(std::vector<Setpoint> setpoints, double start_s);
  // Flies a rest-to-rest minimum-jerk line from the estimated position to `target` at the
  // take-off limits (1 m/s, 1 m/s²), from now.
  void go_to(const Eigen::Vector3d& target, double yaw_rad);

  [[nodiscard]] const TaskPlan& plan() const;
  void step();  // one physics step
  [[nodiscard]] double time_s() const;
  [[nodiscard]] double dt() const;
  [[nodiscard]] BodySample truth() const;
  [[nodiscard]] BodySample estimate() const;
  [[nodiscard]] Eigen::Vector3d imu_accel() const;  // specific force, body frame
  [[nodiscard]] Eigen::Vector3d imu_gyro() const;
  [[nodiscard]] std::array<double, 6> rotor_speeds() const;
  [[nodiscard]] double clearance() const;
  // Rotor hubs in the body frame (m): the vehicle's arms, for drawing it.
  [[nodiscard]] std::vector<Eigen::Vector3d> rotor_hubs_body() const;
  [[nodiscard]] double collision_radius_m() const;
  [[nodiscard]] bool contact_began() const;
  [[nodiscard]] int active_sensor() const;
  // Sensor events (failed/recovered/activated) since the last call, as text.
  std::vector<std::string> take_sensor_events();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mavnav::rosnode
