#include "core/sim_core.hpp"

#include "core/mission_source.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "mavnav/map/distance_field.hpp"
#include "mavnav/map/map_io.hpp"
#include "mavnav/pipeline/flight.hpp"
#include "mavnav/sim/controller.hpp"
#include "mavnav/sim/mission.hpp"
#include "mavnav/sim/vehicle_sim.hpp"

namespace mavnav::rosnode {
namespace {

const char* sim_event_kind(sim::SensorEvent::Kind k) {
  switch (k) {
    case sim::SensorEvent::Kind::kFailed:
      return "failed";
    case sim::SensorEvent::Kind::kRecovered:
      return "recovered";
    case sim::SensorEvent::Kind::kActivated:
      return "activated";
  }
  return "unknown";
}

BodySample body_sample(double t, const sim::RigidBodyState& s) {
  BodySample b;
  b.t_s = t;
  b.position = s.position;
  b.attitude_wxyz = {s.attitude.w(), s.attitude.x(), s.attitude.y(), s.attitude.z()};
  b.velocity = s.velocity;
  b.body_rate = s.body_rate;
  return b;
}

}  // namespace

struct SimCore::Impl {
  sim::Mission mission;
  TaskPlan plan;
  std::unique_ptr<map::VoxelGrid> grid;
  std::unique_ptr<map::DistanceField> truth;
  std::unique_ptr<sim::VehicleSim> vehicle;
  // The reference: setpoints from a topic, or a line; otherwise hold `hold`.
  std::vector<Setpoint> setpoints;
  double setpoints_start_s = 0.0;
  double soft_hover = 0.0;  // sim::Setpoint::soft_hover of the tracked trajectory
  std::optional<sim::MinimumJerkLine> line;
  double line_start_s = 0.0;
  double line_yaw = 0.0;
  sim::Setpoint hold;
  std::size_t events_seen = 0;

  [[nodiscard]] sim::Setpoint reference(double t) const {
    if (line) {
      sim::Setpoint s = line->at(t - line_start_s);
      s.yaw_rad = line_yaw;
      return s;
    }
    if (setpoints.empty()) return hold;
    const double tau = t - setpoints_start_s;
    const auto after = std::upper_bound(setpoints.begin(), setpoints.end(), tau,
                                        [](double v, const Setpoint& s) { return v < s.time_s; });
    sim::Setpoint out;
    out.soft_hover = soft_hover;
    const auto set = [&out](const Setpoint& s) {
      out.position = s.position;
      out.velocity = s.velocity;
      out.acceleration = s.acceleration;
      out.yaw_rad = s.yaw_rad;
      out.yaw_rate_rad_s = s.yaw_rate_rad_s;
    };
    if (after == setpoints.begin()) {
      set(setpoints.front());
    } else if (after == setpoints.end()) {
      set(setpoints.back());
      out.velocity.setZero();
      out.acceleration.setZero();
      out.yaw_rate_rad_s = 0.0;
    } else {
      const Setpoint& a = *(after - 1);
      const Setpoint& b = *after;
      const double u = (tau - a.time_s) / (b.time_s - a.time_s);
      out.position = a.position + u * (b.position - a.position);
      out.velocity = a.velocity + u * (b.velocity - a.velocity);
      out.acceleration = a.acceleration + u * (b.acceleration - a.acceleration);
      out.yaw_rad = a.yaw_rad + u * (b.yaw_rad - a.yaw_rad);
      out.yaw_rate_rad_s = a.yaw_rate_rad_s + u * (b.yaw_rate_rad_s - a.yaw_rate_rad_s);
      // MultiDOFJointTrajectory carries no jerk: the slope of the acceleration between samples
      // restores the controller's body-rate feed-forward that `mavnav fly` gets from the
      // trajectory itself.
      out.jerk = (b.acceleration - a.acceleration) / (b.time_s - a.time_s);
    }
    return out;
  }
};

SimCore::SimCore(const std::string& task, const std::string& mission_file, std::uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  sim::Mission& m = impl_->mission;
  m = load_mission_source(task, mission_file);
  impl_->plan = task_plan_of(m);
  if (!m.map_path.empty()) {
    impl_->grid = std::make_unique<map::VoxelGrid>(map::load_map(m.map_path).grid);
    impl_->truth = std::make_unique<map::DistanceField>(*impl_->grid, map::UnknownPolicy::kFree);
  }
  // `mavnav fly`'s configuration of the mavnav pipeline: its controller gains (65° tilt clamp).
  pipeline::FlightOptions flight;
  sim::MissionConfig config;
  config.seed = seed;
  config.gains = flight.controller;
  impl_->vehicle = std::make_unique<sim::VehicleSim>(m, config, impl_->truth.get());
  impl_->hold.position = m.start_position;
}

SimCore::~SimCore() = default;

const TaskPlan& SimCore::plan() const {
  return impl_->plan;
}

namespace {
// MultiDOFJointTrajectory carries no gain schedule, so the controller applies `mavnav fly`'s own
// rule (pipeline::MavnavPipeline): the soft hover gains at the end of a straight leg — the
// envelope profile's slow glide — and the full gains after a curved (minimum-snap) one.
double soft_hover_of(const std::vector<Setpoint>& setpoints) {
  if (setpoints.size() < 2) return 0.0;
  const Eigen::Vector3d a = setpoints.front().position;
  const Eigen::Vector3d ab = setpoints.back().position - a;
  const double length = ab.norm();
  if (length < 1e-6) return 0.0;
  constexpr double kStraightTolerance = 0.01;  // m from the start–end line
  for (const Setpoint& s : setpoints) {
    if ((s.position - a).cross(ab).norm() / length > kStraightTolerance) return 0.0;
  }
  return 1.0;
}
}  // namespace

void SimCore::track(std::vector<Setpoint> setpoints, double start_s) {
  impl_->line.reset();
  impl_->soft_hover = soft_hover_of(setpoints);
  impl_->setpoints = std::move(setpoints);
  impl_->setpoints_start_s = start_s;
}

void SimCore::go_to(const Eigen::Vector3d& target, double yaw_rad) {
  impl_->setpoints.clear();
  impl_->line.emplace(impl_->vehicle->estimate().position, target, 1.0, 1.0);
  impl_->line_start_s = impl_->vehicle->time_s();
  impl_->line_yaw = yaw_rad;
}

void SimCore::step() {
  impl_->vehicle->step(impl_->reference(impl_->vehicle->time_s()));
}

double SimCore::time_s() const {
  return impl_->vehicle->time_s();
}
double SimCore::dt() const {
  return impl_->vehicle->dt();
}
BodySample SimCore::truth() const {
  return body_sample(time_s(), impl_->vehicle->truth());
}
BodySample SimCore::estimate() const {
  return body_sample(time_s(), impl_->vehicle->estimate());
}
Eigen::Vector3d SimCore::imu_accel() const {
  return impl_->vehicle->imu().accel;
}
Eigen::Vector3d SimCore::imu_gyro() const {
  return impl_->vehicle->imu().gyro;
}
std::array<double, 6> SimCore::rotor_speeds() const {
  std::array<double, 6> out{};
  for (int i = 0; i < 6; ++i) out[static_cast<std::size_t>(i)] = impl_->vehicle->rotor_speeds()[i];
  return out;
}
std::vector<Eigen::Vector3d> SimCore::rotor_hubs_body() const {
  const VehicleParams& v = impl_->vehicle->vehicle();
  std::vector<Eigen::Vector3d> hubs;
  for (const double angle : v.arm_angles_rad) {
    hubs.emplace_back(v.arm_length_m * std::cos(angle), v.arm_length_m * std::sin(angle), 0.0);
  }
  return hubs;
}
double SimCore::collision_radius_m() const {
  return impl_->vehicle->vehicle().collision_radius_m;
}
double SimCore::clearance() const {
  return impl_->vehicle->clearance();
}
bool SimCore::contact_began() const {
  return impl_->vehicle->contact_began();
}
int SimCore::active_sensor() const {
  return impl_->vehicle->estimator().active_sensor();
}

std::vector<std::string> SimCore::take_sensor_events() {
  std::vector<std::string> out;
  const auto& events = impl_->vehicle->estimator().events();
  for (; impl_->events_seen < events.size(); ++impl_->events_seen) {
    const auto& e = events[impl_->events_seen];
    out.push_back("sensor " + std::to_string(e.sensor) + " " + sim_event_kind(e.kind) + " (" +
                  sim::to_string(e.reason) + ") at " + std::to_string(e.t_s) + " s");
  }
  return out;
}

}  // namespace mavnav::rosnode
