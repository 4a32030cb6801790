// One simulated vehicle, stepped from outside: the physics, sensors, estimator and position
// controller of a mission, without the mission's own schedule, planner or judge. For front ends
// that drive the simulation themselves — the ROS simulator node advances it step by step and takes
// its setpoints from topics.
//
// Each step() does what run_mission does in one physics step, in the same order and with the same
// seed streams: the controller acts on the estimate (with the position integral, and the hover
// gains of Setpoint::soft_hover scaled down in wind), then wind, rigid body, IMU, pose sensors and
// estimator advance by 1/physics_rate_hz. Contact with the world (map truth and the ground plane
// z = 0) is judged as run_mission's judge does, from the moment the vehicle first has clearance
// (a take-off from the ground is not a collision).
#pragma once

#include <Eigen/Core>
#include <memory>

#include "mavnav/map/distance_field.hpp"
#include "mavnav/sim/controller.hpp"
#include "mavnav/sim/dynamics.hpp"
#include "mavnav/sim/estimator.hpp"
#include "mavnav/sim/mission.hpp"
#include "mavnav/sim/sensors.hpp"

namespace mavnav::sim {

// The judge's clearance of p from `field` (null: none) and the ground plane, as run_mission's
// judge computes it (DistanceField::exact_clearance: exact wherever a collision could be declared).
double judged_clearance(const map::DistanceField* field, const Eigen::Vector3d& p, double radius);

class VehicleSim {
 public:
  // The vehicle at the mission's start (resting on the ground when start_on_ground), its pose
  // sensors, IMU and wind; config's seed, vehicle, physics rate, gains and estimator. `truth` is
  // the world for contact (UnknownPolicy::kFree, null for the ground plane only) and must outlive
  // the simulator. Throws mavnav::Error on a physics rate below 500 Hz or no pose sensor.
  VehicleSim(const Mission& mission, const MissionConfig& config, const map::DistanceField* truth);

  // Advances one physics step tracking `setpoint`.
  void step(const Setpoint& setpoint);

  [[nodiscard]] double time_s() const { return static_cast<double>(steps_) * dt_; }
  [[nodiscard]] long steps() const { return steps_; }
  [[nodiscard]] double dt() const { return dt_; }
  [[nodiscard]] const RigidBodyState& truth() const { return body_.state(); }
  [[nodiscard]] const RigidBodyState& estimate() const { return estimator_.state(); }
  [[nodiscard]] const Estimator& estimator() const { return estimator_; }
  [[nodiscard]] const ImuSample& imu() const { return imu_sample_; }
  [[nodiscard]] const RotorVector& rotor_speeds() const { return body_.rotor_speeds(); }
  [[nodiscard]] const VehicleParams& vehicle() const { return body_.vehicle(); }
  // Judged clearance of the true position after the last step.
  [[nodiscard]] double clearance() const { return clearance_; }
  [[nodiscard]] bool in_contact() const { return in_contact_; }
  // The last step began a contact episode.
  [[nodiscard]] bool contact_began() const { return contact_began_; }

 private:
  const map::DistanceField* truth_;
  double dt_;
  long steps_ = 0;
  Multirotor body_;
  Wind wind_;
  Imu imu_;
  std::vector<PoseSensor> sensors_;
  Estimator estimator_;
  LeeController controller_;
  PositionIntegrator integrator_;
  ImuSample imu_sample_;
  double clearance_ = 0.0;
  bool armed_ = false;
  bool in_contact_ = false;
  bool contact_began_ = false;
};

}  // namespace mavnav::sim
