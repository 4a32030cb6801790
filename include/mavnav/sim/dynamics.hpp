// The flight simulator's plant: rigid-body dynamics of the hexacopter, its rotors and the wind.
//
// The vehicle is a rigid body (world frame: metres, z up; body frame: x forward, z along the
// thrust) driven by six rotors whose speeds follow the commanded speeds with first-order lags
// (faster spinning up than down, as in RotorS' motor model). Each rotor pushes k_f·ω² along body z
// and twists the body by −spin·k_m·k_f·ω² about it; RotorS' rotor drag −k_d·|ω|·v_air⊥ opposes the
// air-relative velocity in the rotor plane, which is the model's linear drag. Gravity is 9.81 m/s²
// as in RotorS. The body is integrated with classic RK4 (quaternion attitude, renormalised every
// step) at a fixed step, with the rotor forces held over the step (zero-order hold: the rotor lag
// is integrated exactly before it). A vehicle that starts on the ground stays there, at rest, until
// its thrust lifts it; there is no later ground contact — touching anything is a collision.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>

#include "mavnav/core/vehicle.hpp"
#include "mavnav/sim/noise.hpp"

namespace mavnav::sim {

using ::mavnav::kGravity;
inline constexpr int kRotorCount = 6;

using RotorVector = Eigen::Matrix<double, kRotorCount, 1>;

struct RigidBodyState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();            // world, m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();            // world, m/s
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // rotates body into world
  Eigen::Vector3d body_rate = Eigen::Vector3d::Zero();           // body frame, rad/s
};

// Rows: body torque x, y, z (N·m) and collective thrust (N) per squared rotor speed (rad²/s²).
// Throws mavnav::Error unless the vehicle has exactly six rotors.
Eigen::Matrix<double, 4, kRotorCount> allocation_matrix(const VehicleParams& vehicle);

// Speed of every rotor that holds the vehicle level in still air: √(m·g / (n·k_f)).
double hover_rotor_speed(const VehicleParams& vehicle);

struct WindParams {
  Eigen::Vector3d mean_m_s = Eigen::Vector3d::Zero();  // world frame
  double gust_sigma_m_s = 0.0;        // stationary standard deviation of each gust component
  double gust_time_constant_s = 2.0;  // correlation time of the gusts
};

// Constant wind plus gusts: an Ornstein–Uhlenbeck process per world axis, integrated exactly.
class Wind {
 public:
  Wind(const WindParams& params, std::uint64_t seed);
  void step(double dt);
  [[nodiscard]] Eigen::Vector3d velocity() const { return params_.mean_m_s + gust_; }

 private:
  WindParams params_;
  GaussianNoise noise_;
  Eigen::Vector3d gust_ = Eigen::Vector3d::Zero();
};

class Multirotor {
 public:
  // Throws mavnav::Error unless the vehicle has exactly six rotors and positive parameters.
  explicit Multirotor(const VehicleParams& vehicle);

  // Places the vehicle; `landed` means resting on the ground with the rotors stopped, otherwise the
  // rotors start at `rotor_speeds` (default: hover speed).
  void reset(const RigidBodyState& state, bool landed,
             const std::optional<RotorVector>& rotor_speeds = std::nullopt);

  // Advances by dt: rotor lag toward `commanded_speed` (clamped to [0, ω_max]), then one RK4 step.
  void step(const RotorVector& commanded_speed, const Eigen::Vector3d& wind_world, double dt);

  [[nodiscard]] const RigidBodyState& state() const { return state_; }
  [[nodiscard]] const RotorVector& rotor_speeds() const { return rotor_speed_; }
  [[nodiscard]] bool landed() const { return landed_; }
  // What an ideal accelerometer reads: non-gravitational force per mass, body frame (m/s²).
  [[nodiscard]] const Eigen::Vector3d& specific_force_body() const { return specific_force_; }
  [[nodiscard]] const VehicleParams& vehicle() const { return vehicle_; }
  [[nodiscard]] double mass_kg() const { return mass_; }

 private:
  struct Derivative {
    Eigen::Vector3d velocity;
    Eigen::Vector3d acceleration;
    Eigen::Vector4d attitude_rate;  // quaternion coefficients (x, y, z, w)
    Eigen::Vector3d angular_acceleration;
  };
  [[nodiscard]] Derivative derivative(const Eigen::Vector3d& velocity,
                                      const Eigen::Quaterniond& attitude,
                                      const Eigen::Vector3d& body_rate) const;
  [[nodiscard]] Eigen::Vector3d drag_body(const Eigen::Vector3d& air_velocity_body) const;

  VehicleParams vehicle_;
  double mass_;
  Eigen::Vector3d inertia_;
  Eigen::Matrix<double, 4, kRotorCount> allocation_;
  RigidBodyState state_;
  RotorVector rotor_speed_ = RotorVector::Zero();
  bool landed_ = false;
  Eigen::Vector3d specific_force_ = Eigen::Vector3d::Zero();
  // Held over one step.
  Eigen::Vector3d torque_ = Eigen::Vector3d::Zero();
  double thrust_ = 0.0;
  double drag_per_air_speed_ = 0.0;  // k_d·Σ|ω_i|
  Eigen::Vector3d wind_ = Eigen::Vector3d::Zero();
};

}  // namespace mavnav::sim
