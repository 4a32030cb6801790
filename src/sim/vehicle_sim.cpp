#include "mavnav/sim/vehicle_sim.hpp"

#include <algorithm>
#include <cmath>

#include "mavnav/core/error.hpp"
#include "mavnav/sim/noise.hpp"

namespace mavnav::sim {
namespace {

RigidBodyState start_state(const Mission& mission) {
  RigidBodyState s;
  s.position = mission.start_position;
  return s;
}

std::vector<PoseSensor> make_sensors(const Mission& mission, std::uint64_t seed) {
  std::vector<PoseSensor> sensors;
  for (std::size_t i = 0; i < mission.pose_sensors.size(); ++i) {
    sensors.emplace_back(mission.pose_sensors[i], static_cast<int>(i), derive_seed(seed, 2 + i));
  }
  return sensors;
}

double checked_dt(const Mission& mission, const MissionConfig& config) {
  if (!std::isfinite(config.physics_rate_hz) || config.physics_rate_hz < 500.0) {
    throw Error(ErrorKind::kBadInput, "vehicle sim: physics rate must be ≥ 500 Hz");
  }
  if (mission.pose_sensors.empty()) {
    throw Error(ErrorKind::kBadInput,
                "vehicle sim: mission '" + mission.name + "' needs at least one pose sensor");
  }
  return 1.0 / config.physics_rate_hz;
}

}  // namespace

double judged_clearance(const map::DistanceField* field, const Eigen::Vector3d& p, double radius) {
  const double ground = p.z();
  return field ? std::min(ground, field->exact_clearance(p, radius)) : ground;
}

VehicleSim::VehicleSim(const Mission& mission, const MissionConfig& config,
                       const map::DistanceField* truth)
    : truth_(truth),
      dt_(checked_dt(mission, config)),
      body_(config.vehicle),
      wind_(mission.wind, derive_seed(config.seed, 0)),
      imu_(mission.imu, derive_seed(config.seed, 1)),
      sensors_(make_sensors(mission, config.seed)),
      estimator_(config.estimator, mission.pose_sensors, start_state(mission), 0.0),
      controller_(config.vehicle, config.gains),
      integrator_(config.gains, config.vehicle.total_mass_kg()) {
  body_.reset(start_state(mission), mission.start_on_ground);
  const double radius = config.vehicle.collision_radius_m;
  clearance_ = judged_clearance(truth_, mission.start_position, radius);
  armed_ = clearance_ >= radius;
}

void VehicleSim::step(const Setpoint& reference) {
  Setpoint setpoint = reference;
  if (setpoint.soft_hover > 0.0) setpoint.soft_hover *= integrator_.hover_share();
  const ControlOutput control =
      controller_.compute(estimator_.state(), setpoint, integrator_.acceleration());
  integrator_.update(estimator_.state(), setpoint, control, dt_);
  wind_.step(dt_);
  body_.step(control.rotor_speed_rad_s, wind_.velocity(), dt_);
  ++steps_;
  const double t = time_s();
  const RigidBodyState& truth = body_.state();
  const double radius = body_.vehicle().collision_radius_m;
  clearance_ = judged_clearance(truth_, truth.position, radius);
  contact_began_ = false;
  if (!armed_) {
    armed_ = clearance_ >= radius;
  } else if (clearance_ < radius) {
    contact_began_ = !in_contact_;
    in_contact_ = true;
  } else {
    in_contact_ = false;
  }
  imu_sample_ = imu_.measure(t, body_.specific_force_body(), truth.body_rate, dt_);
  estimator_.predict(imu_sample_, dt_);
  for (auto& sensor : sensors_) {
    if (const auto m = sensor.poll(t, truth)) estimator_.update(*m);
  }
  estimator_.check_timeouts(t);
}

}  // namespace mavnav::sim
