// Simulated sensors: an IMU and 6-DoF pose sensors (motion capture / visual odometry), with
// injectable failures.
//
// IMU (sampled every physics step, 1 kHz by default): accelerometer = specific force + bias +
// white noise, gyroscope = body rate + bias + white noise, both biases random walks from a random
// turn-on value. Defaults are RotorS' ADIS16448 figures. Pose sensor: the true pose sampled at its
// rate, perturbed by white noise (σ_pos 0.01 m, σ_att 0.017 rad about a random axis) and delivered
// `delay_s` later. Failures act on a time interval [start_s, end_s):
// - dropout: nothing is delivered;
// - frozen: the last good sample is delivered again and again (bit-identical values, new stamps);
// - growing bias: position offset magnitude·(t − start) along a seeded random unit direction;
// - noise burst: both noise σ multiplied by magnitude.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "mavnav/sim/dynamics.hpp"
#include "mavnav/sim/noise.hpp"

namespace mavnav::sim {

struct ImuParams {
  double gyro_noise_density = 3.3937e-4;       // rad/s/√Hz
  double gyro_bias_random_walk = 3.8785e-5;    // rad/s²/√Hz
  double gyro_turn_on_bias_sigma = 8.7266e-3;  // rad/s
  double accel_noise_density = 4.0e-3;         // m/s²/√Hz
  double accel_bias_random_walk = 6.0e-3;      // m/s³/√Hz
  double accel_turn_on_bias_sigma = 0.196;     // m/s²
};

struct ImuSample {
  double t_s = 0.0;
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // specific force, body frame, m/s²
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // body rate, rad/s
};

class Imu {
 public:
  Imu(const ImuParams& params, std::uint64_t seed);
  // One sample over an interval dt (white-noise σ = density/√dt; biases walk by rw·√dt).
  ImuSample measure(double t_s, const Eigen::Vector3d& specific_force_body,
                    const Eigen::Vector3d& body_rate, double dt);
  [[nodiscard]] const Eigen::Vector3d& accel_bias() const { return accel_bias_; }
  [[nodiscard]] const Eigen::Vector3d& gyro_bias() const { return gyro_bias_; }

 private:
  ImuParams params_;
  GaussianNoise noise_;
  Eigen::Vector3d accel_bias_;
  Eigen::Vector3d gyro_bias_;
};

enum class FailureKind { kDropout, kFrozen, kGrowingBias, kNoiseBurst };
const char* to_string(FailureKind kind);

struct SensorFailure {
  FailureKind kind = FailureKind::kDropout;
  double start_s = 0.0;
  double end_s = std::numeric_limits<double>::infinity();
  double magnitude = 0.0;  // growing bias: m/s; noise burst: σ factor; otherwise unused
};

struct PoseSensorParams {
  double rate_hz = 100.0;
  double delay_s = 0.01;
  double sigma_position_m = 0.01;
  double sigma_attitude_rad = 0.017;
  std::vector<SensorFailure> failures;
};

struct PoseMeasurement {
  int sensor = 0;
  double stamp_s = 0.0;    // when the pose was true
  double arrival_s = 0.0;  // when the estimator receives it
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();
};

class PoseSensor {
 public:
  // Throws mavnav::Error on a non-positive rate, negative delay or noise, or a delay longer than
  // the sensor can buffer (kMaxPending samples).
  PoseSensor(const PoseSensorParams& params, int id, std::uint64_t seed);

  // Called every physics step with the true state at t_s; returns a measurement arriving now.
  std::optional<PoseMeasurement> poll(double t_s, const RigidBodyState& truth);

  static constexpr int kMaxPending = 32;

 private:
  [[nodiscard]] const SensorFailure* active_failure(double t_s) const;

  PoseSensorParams params_;
  int id_;
  GaussianNoise noise_;
  double period_s_;
  double next_sample_s_ = 0.0;
  Eigen::Vector3d bias_direction_;
  std::optional<PoseMeasurement> last_good_;
  std::array<PoseMeasurement, kMaxPending> pending_;
  int pending_head_ = 0;
  int pending_count_ = 0;
};

}  // namespace mavnav::sim
