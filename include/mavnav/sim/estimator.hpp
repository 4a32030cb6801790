// On-board state estimation: an error-state Kalman filter fusing the IMU with pose sensors, with
// per-sensor health monitoring and switching to a healthy sensor (EuRoC Task 4.2).
//
// Nominal state: position, velocity (world), attitude (body→world quaternion), accelerometer and
// gyro biases. The IMU drives the nominal state every sample (strapdown: a = R(f − b_a) + g,
// q ← q ⊗ Exp((ω − b_g)·dt)); the 15-dim error covariance (δp, δv, δθ body-frame attitude error,
// δb_a, δb_g) is propagated at a lower rate over the accumulated interval, which is accurate at
// 1 kHz IMU / 100 Hz covariance and keeps the per-step cost small (Solà, "Quaternion kinematics
// for the error-state Kalman filter", 2017, §5).
//
// Pose measurements are delayed: the innovation is formed against the nominal pose stored at the
// measurement's stamp (a short history ring), and the correction is applied to the current state
// (the usual "lagged innovation" approximation, exact for constant error over the delay).
//
// Sensor switching: one sensor is active and corrects the filter; every sensor's measurements are
// tested against the estimate (χ², 6 dof). A sensor is declared failed when (a) nothing arrived for
// `timeout_s`, (b) it repeats a bit-identical pose (frozen output — impossible with real noise), or
// (c) `rejections_to_fail` consecutive measurements fail the gate (bias jump, noise burst, drift
// faster than the filter follows). When the active sensor fails the healthiest other sensor takes
// over; a failed sensor is re-admitted (as standby) after `passes_to_recover` consecutive passes.
// Limitation: a bias that grows slowly on the *active* sensor is followed by the filter and then
// blamed on the standby — with two sensors a slow drift cannot be attributed.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <span>
#include <vector>

#include "mavnav/sim/dynamics.hpp"
#include "mavnav/sim/sensors.hpp"

namespace mavnav::sim {

struct EstimatorParams {
  // Process noise; defaults match the simulated IMU.
  double accel_noise_density = 4.0e-3;
  double gyro_noise_density = 3.3937e-4;
  double accel_bias_random_walk = 6.0e-3;
  double gyro_bias_random_walk = 3.8785e-5;
  // Initial uncertainty.
  double initial_position_sigma_m = 0.02;
  double initial_velocity_sigma_m_s = 0.05;
  double initial_attitude_sigma_rad = 0.03;
  double initial_accel_bias_sigma = 0.3;
  double initial_gyro_bias_sigma = 0.02;
  double covariance_period_s = 0.01;
  double gate_chi2 = 22.458;  // χ²(6) at p = 0.999
  int rejections_to_fail = 10;
  int passes_to_recover = 100;
  double timeout_s = 0.1;
};

enum class SensorHealth { kHealthy, kFailed };
enum class FailureReason { kNone, kTimeout, kFrozen, kInnovation };
const char* to_string(FailureReason reason);

struct SensorStatus {
  SensorHealth health = SensorHealth::kHealthy;
  FailureReason reason = FailureReason::kNone;
  int consecutive_rejections = 0;
  int consecutive_passes = 0;
  long accepted = 0;  // measurements that corrected the filter
  long rejected = 0;  // measurements that failed the gate
  double last_arrival_s = 0.0;
  double last_chi2 = 0.0;
};

struct SensorEvent {
  double t_s = 0.0;
  int sensor = 0;
  enum class Kind { kFailed, kRecovered, kActivated } kind = Kind::kFailed;
  FailureReason reason = FailureReason::kNone;
};

class Estimator {
 public:
  using Covariance = Eigen::Matrix<double, 15, 15>;

  // `sensors` gives each pose sensor's noise (its measurement model); `initial` the starting pose
  // (velocity and rate taken as given, biases unknown = 0). Throws mavnav::Error on no sensors or
  // non-positive parameters.
  Estimator(const EstimatorParams& params, std::span<const PoseSensorParams> sensors,
            const RigidBodyState& initial, double t_s = 0.0);

  void predict(const ImuSample& imu, double dt);
  void update(const PoseMeasurement& m);
  // Declares sensors that have been silent for timeout_s failed; call once per step.
  void check_timeouts(double t_s);

  // Estimated state; body_rate is the bias-corrected gyro.
  [[nodiscard]] const RigidBodyState& state() const { return state_; }
  [[nodiscard]] const Eigen::Vector3d& accel_bias() const { return accel_bias_; }
  [[nodiscard]] const Eigen::Vector3d& gyro_bias() const { return gyro_bias_; }
  [[nodiscard]] const Covariance& covariance() const { return covariance_; }
  [[nodiscard]] int active_sensor() const { return active_; }  // −1 when none is healthy
  [[nodiscard]] const std::vector<SensorStatus>& sensors() const { return status_; }
  [[nodiscard]] const std::vector<SensorEvent>& events() const { return events_; }

 private:
  struct PastPose {
    double t_s = -1e300;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();
  };
  static constexpr int kHistory = 256;

  void propagate_covariance();
  void fail(int sensor, FailureReason reason, double t_s);
  void activate_best(double t_s);
  [[nodiscard]] const PastPose& pose_at(double stamp_s) const;

  EstimatorParams params_;
  std::vector<Eigen::Matrix<double, 6, 1>> measurement_variance_;
  RigidBodyState state_;
  Eigen::Vector3d accel_bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();
  Covariance covariance_;
  // Accumulated over the current covariance interval.
  double pending_dt_ = 0.0;
  Eigen::Vector3d pending_force_ = Eigen::Vector3d::Zero();  // Σ f̂·dt (body)
  Eigen::Vector3d pending_rate_ = Eigen::Vector3d::Zero();   // Σ ω̂·dt (body)
  std::array<PastPose, kHistory> history_;
  int history_head_ = 0;
  double t_s_ = 0.0;
  int active_ = 0;
  std::vector<SensorStatus> status_;
  std::vector<std::optional<PoseMeasurement>> previous_;
  std::vector<SensorEvent> events_;
};

}  // namespace mavnav::sim
