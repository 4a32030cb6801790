#include "mavnav/sim/sensors.hpp"

#include <cmath>

#include "mavnav/core/error.hpp"

namespace mavnav::sim {

Imu::Imu(const ImuParams& params, std::uint64_t seed) : params_(params), noise_(seed) {
  const bool valid = params.gyro_noise_density >= 0 && params.gyro_bias_random_walk >= 0 &&
                     params.gyro_turn_on_bias_sigma >= 0 && params.accel_noise_density >= 0 &&
                     params.accel_bias_random_walk >= 0 && params.accel_turn_on_bias_sigma >= 0;
  if (!valid) throw Error(ErrorKind::kBadInput, "imu: noise parameters must be ≥ 0");
  accel_bias_ = params_.accel_turn_on_bias_sigma * noise_.vector3();
  gyro_bias_ = params_.gyro_turn_on_bias_sigma * noise_.vector3();
}

ImuSample Imu::measure(double t_s, const Eigen::Vector3d& specific_force_body,
                       const Eigen::Vector3d& body_rate, double dt) {
  const double root_dt = std::sqrt(dt);
  accel_bias_ += params_.accel_bias_random_walk * root_dt * noise_.vector3();
  gyro_bias_ += params_.gyro_bias_random_walk * root_dt * noise_.vector3();
  ImuSample s;
  s.t_s = t_s;
  s.accel = specific_force_body + accel_bias_ +
            (params_.accel_noise_density / root_dt) * noise_.vector3();
  s.gyro = body_rate + gyro_bias_ + (params_.gyro_noise_density / root_dt) * noise_.vector3();
  return s;
}

const char* to_string(FailureKind kind) {
  switch (kind) {
    case FailureKind::kDropout:
      return "dropout";
    case FailureKind::kFrozen:
      return "frozen";
    case FailureKind::kGrowingBias:
      return "growing_bias";
    case FailureKind::kNoiseBurst:
      return "noise_burst";
  }
  return "unknown";
}

PoseSensor::PoseSensor(const PoseSensorParams& params, int id, std::uint64_t seed)
    : params_(params), id_(id), noise_(seed) {
  if (!(params.rate_hz > 0) || !std::isfinite(params.rate_hz) || !(params.delay_s >= 0) ||
      !(params.sigma_position_m >= 0) || !(params.sigma_attitude_rad >= 0)) {
    throw Error(ErrorKind::kBadInput,
                "pose sensor " + std::to_string(id) + ": rate must be > 0, delay and noise ≥ 0");
  }
  period_s_ = 1.0 / params.rate_hz;
  if (params.delay_s > (kMaxPending - 1) * period_s_) {
    throw Error(ErrorKind::kBadInput, "pose sensor " + std::to_string(id) + ": delay exceeds " +
                                          std::to_string(kMaxPending - 1) + " sample periods");
  }
  for (const auto& f : params.failures) {
    if (!std::isfinite(f.start_s) || !(f.end_s > f.start_s) || !std::isfinite(f.magnitude)) {
      throw Error(ErrorKind::kBadInput, "pose sensor " + std::to_string(id) +
                                            ": failure needs start < end and a finite magnitude");
    }
  }
  bias_direction_ = noise_.vector3();
  if (bias_direction_.norm() < 1e-9) bias_direction_ = Eigen::Vector3d::UnitX();
  bias_direction_.normalize();
}

const SensorFailure* PoseSensor::active_failure(double t_s) const {
  for (const auto& f : params_.failures) {
    if (t_s >= f.start_s && t_s < f.end_s) return &f;
  }
  return nullptr;
}

std::optional<PoseMeasurement> PoseSensor::poll(double t_s, const RigidBodyState& truth) {
  // Half a microsecond of slack absorbs the rounding of t = k·dt.
  constexpr double kSlack = 5e-7;
  if (t_s + kSlack >= next_sample_s_) {
    next_sample_s_ += period_s_;
    const SensorFailure* failure = active_failure(t_s);
    const FailureKind kind = failure ? failure->kind : FailureKind::kNoiseBurst;
    std::optional<PoseMeasurement> sample;
    if (failure && kind == FailureKind::kDropout) {
      // nothing leaves the sensor
    } else if (failure && kind == FailureKind::kFrozen) {
      if (last_good_) sample = *last_good_;
    } else {
      const double noise_factor = failure ? failure->magnitude : 1.0;
      PoseMeasurement m;
      m.position = truth.position + noise_factor * params_.sigma_position_m * noise_.vector3();
      // Rotation vector with isotropic σ per axis.
      const Eigen::Vector3d tilt = noise_factor * params_.sigma_attitude_rad * noise_.vector3();
      const double angle = tilt.norm();
      const Eigen::Quaterniond error =
          angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, tilt / angle))
                    : Eigen::Quaterniond::Identity();
      m.attitude = (truth.attitude * error).normalized();
      if (failure && kind == FailureKind::kGrowingBias) {
        m.position += failure->magnitude * (t_s - failure->start_s) * bias_direction_;
      } else {
        last_good_ = m;
      }
      sample = m;
    }
    if (sample && pending_count_ < kMaxPending) {
      sample->sensor = id_;
      sample->stamp_s = t_s;
      sample->arrival_s = t_s + params_.delay_s;
      pending_[static_cast<std::size_t>((pending_head_ + pending_count_) % kMaxPending)] = *sample;
      ++pending_count_;
    }
  }
  if (pending_count_ > 0) {
    const PoseMeasurement& front = pending_[static_cast<std::size_t>(pending_head_)];
    if (front.arrival_s <= t_s + kSlack) {
      PoseMeasurement out = front;
      pending_head_ = (pending_head_ + 1) % kMaxPending;
      --pending_count_;
      return out;
    }
  }
  return std::nullopt;
}

}  // namespace mavnav::sim
