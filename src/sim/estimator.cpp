#include "mavnav/sim/estimator.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <string>

#include "mavnav/core/error.hpp"

namespace mavnav::sim {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Quaterniond exp_rotation(const Eigen::Vector3d& rotation_vector) {
  const double angle = rotation_vector.norm();
  if (angle < 1e-12) {
    return Eigen::Quaterniond(1.0, 0.5 * rotation_vector.x(), 0.5 * rotation_vector.y(),
                              0.5 * rotation_vector.z())
        .normalized();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation_vector / angle));
}

}  // namespace

const char* to_string(FailureReason reason) {
  switch (reason) {
    case FailureReason::kNone:
      return "none";
    case FailureReason::kTimeout:
      return "timeout";
    case FailureReason::kFrozen:
      return "frozen";
    case FailureReason::kInnovation:
      return "innovation";
  }
  return "unknown";
}

Estimator::Estimator(const EstimatorParams& params, std::span<const PoseSensorParams> sensors,
                     const RigidBodyState& initial, double t_s)
    : params_(params), state_(initial), t_s_(t_s) {
  if (sensors.empty()) throw Error(ErrorKind::kBadInput, "estimator: needs at least one sensor");
  if (!(params.covariance_period_s > 0) || !(params.gate_chi2 > 0) ||
      params.rejections_to_fail < 1 || params.passes_to_recover < 1 || !(params.timeout_s > 0)) {
    throw Error(ErrorKind::kBadInput,
                "estimator: covariance period, gate, counts and timeout must be positive");
  }
  for (const auto& s : sensors) {
    Eigen::Matrix<double, 6, 1> variance;
    // A floor keeps S invertible for a noiseless sensor.
    const double sp = std::max(s.sigma_position_m, 1e-4);
    const double sa = std::max(s.sigma_attitude_rad, 1e-4);
    variance << sp * sp, sp * sp, sp * sp, sa * sa, sa * sa, sa * sa;
    measurement_variance_.push_back(variance);
    SensorStatus status;
    status.last_arrival_s = t_s;
    status_.push_back(status);
    previous_.emplace_back();
  }
  state_.attitude.normalize();
  covariance_.setZero();
  const auto set_block = [&](int at, double sigma) {
    covariance_.block<3, 3>(at, at) = sigma * sigma * Eigen::Matrix3d::Identity();
  };
  set_block(0, params.initial_position_sigma_m);
  set_block(3, params.initial_velocity_sigma_m_s);
  set_block(6, params.initial_attitude_sigma_rad);
  set_block(9, params.initial_accel_bias_sigma);
  set_block(12, params.initial_gyro_bias_sigma);
  for (auto& past : history_) {
    past.t_s = t_s;
    past.position = state_.position;
    past.attitude = state_.attitude;
  }
}

void Estimator::predict(const ImuSample& imu, double dt) {
  const Eigen::Vector3d force = imu.accel - accel_bias_;
  const Eigen::Vector3d rate = imu.gyro - gyro_bias_;
  Eigen::Vector3d acceleration = state_.attitude * force;
  acceleration.z() -= kGravity;
  state_.position += dt * state_.velocity + 0.5 * dt * dt * acceleration;
  state_.velocity += dt * acceleration;
  state_.attitude = (state_.attitude * exp_rotation(rate * dt)).normalized();
  state_.body_rate = rate;
  t_s_ = imu.t_s;

  pending_dt_ += dt;
  pending_force_ += dt * force;
  pending_rate_ += dt * rate;
  if (pending_dt_ >= params_.covariance_period_s - 1e-9) propagate_covariance();

  history_head_ = (history_head_ + 1) % kHistory;
  PastPose& past = history_[static_cast<std::size_t>(history_head_)];
  past.t_s = t_s_;
  past.position = state_.position;
  past.attitude = state_.attitude;
}

void Estimator::propagate_covariance() {
  const double h = pending_dt_;
  const Eigen::Vector3d force = pending_force_ / h;
  const Eigen::Vector3d rate = pending_rate_ / h;
  const Eigen::Matrix3d rotation = state_.attitude.toRotationMatrix();
  Covariance f = Covariance::Identity();
  f.block<3, 3>(0, 3) = h * Eigen::Matrix3d::Identity();
  f.block<3, 3>(3, 6) = -h * rotation * skew(force);
  f.block<3, 3>(3, 9) = -h * rotation;
  f.block<3, 3>(6, 6) -= h * skew(rate);
  f.block<3, 3>(6, 12) = -h * Eigen::Matrix3d::Identity();
  covariance_ = f * covariance_ * f.transpose();
  const auto add_noise = [&](int at, double density) {
    covariance_.diagonal().segment<3>(at).array() += density * density * h;
  };
  add_noise(3, params_.accel_noise_density);
  add_noise(6, params_.gyro_noise_density);
  add_noise(9, params_.accel_bias_random_walk);
  add_noise(12, params_.gyro_bias_random_walk);
  covariance_ = 0.5 * (covariance_ + covariance_.transpose()).eval();
  pending_dt_ = 0.0;
  pending_force_.setZero();
  pending_rate_.setZero();
}

const Estimator::PastPose& Estimator::pose_at(double stamp_s) const {
  int best = history_head_;
  double best_gap = std::abs(history_[static_cast<std::size_t>(best)].t_s - stamp_s);
  for (int back = 1; back < kHistory; ++back) {
    const int i = (history_head_ - back + kHistory) % kHistory;
    const double gap = std::abs(history_[static_cast<std::size_t>(i)].t_s - stamp_s);
    if (gap > best_gap) break;  // stamps decrease going back: the gap only grows from here
    best = i;
    best_gap = gap;
  }
  return history_[static_cast<std::size_t>(best)];
}

void Estimator::fail(int sensor, FailureReason reason, double t_s) {
  auto& s = status_[static_cast<std::size_t>(sensor)];
  s.health = SensorHealth::kFailed;
  s.reason = reason;
  s.consecutive_passes = 0;
  events_.push_back({t_s, sensor, SensorEvent::Kind::kFailed, reason});
  if (sensor == active_) activate_best(t_s);
}

void Estimator::activate_best(double t_s) {
  int best = -1;
  for (int i = 0; i < static_cast<int>(status_.size()); ++i) {
    const auto& s = status_[static_cast<std::size_t>(i)];
    if (s.health != SensorHealth::kHealthy) continue;
    if (best < 0 ||
        s.consecutive_passes > status_[static_cast<std::size_t>(best)].consecutive_passes) {
      best = i;
    }
  }
  active_ = best;
  if (best >= 0)
    events_.push_back({t_s, best, SensorEvent::Kind::kActivated, FailureReason::kNone});
}

void Estimator::check_timeouts(double t_s) {
  for (int i = 0; i < static_cast<int>(status_.size()); ++i) {
    const auto& s = status_[static_cast<std::size_t>(i)];
    if (s.health == SensorHealth::kHealthy && t_s - s.last_arrival_s > params_.timeout_s) {
      fail(i, FailureReason::kTimeout, t_s);
    }
  }
}

void Estimator::update(const PoseMeasurement& m) {
  if (m.sensor < 0 || m.sensor >= static_cast<int>(status_.size())) {
    throw Error(ErrorKind::kBadInput,
                "estimator: measurement from unknown sensor " + std::to_string(m.sensor));
  }
  const auto index = static_cast<std::size_t>(m.sensor);
  SensorStatus& s = status_[index];
  s.last_arrival_s = m.arrival_s;
  auto& previous = previous_[index];
  const bool repeated = previous && previous->position == m.position &&
                        previous->attitude.coeffs() == m.attitude.coeffs();
  previous = m;
  if (repeated) {
    s.consecutive_passes = 0;
    if (s.health == SensorHealth::kHealthy) fail(m.sensor, FailureReason::kFrozen, m.arrival_s);
    return;
  }

  const PastPose& past = pose_at(m.stamp_s);
  Eigen::Matrix<double, 6, 1> innovation;
  innovation.head<3>() = m.position - past.position;
  Eigen::Quaterniond delta = past.attitude.conjugate() * m.attitude;
  if (delta.w() < 0) delta.coeffs() = -delta.coeffs();
  innovation.tail<3>() = 2.0 * delta.vec();

  // H selects δp and δθ.
  Eigen::Matrix<double, 15, 6> ph;
  ph.leftCols<3>() = covariance_.middleCols<3>(0);
  ph.rightCols<3>() = covariance_.middleCols<3>(6);
  Eigen::Matrix<double, 6, 6> innovation_cov;
  innovation_cov.topRows<3>() = ph.middleRows<3>(0);
  innovation_cov.bottomRows<3>() = ph.middleRows<3>(6);
  innovation_cov.diagonal() += measurement_variance_[index];
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> solver(innovation_cov);
  const Eigen::Matrix<double, 6, 1> weighted = solver.solve(innovation);
  s.last_chi2 = innovation.dot(weighted);
  const bool pass = std::isfinite(s.last_chi2) && s.last_chi2 <= params_.gate_chi2;
  if (pass) {
    s.consecutive_rejections = 0;
    ++s.consecutive_passes;
  } else {
    ++s.rejected;
    ++s.consecutive_rejections;
    s.consecutive_passes = 0;
  }
  if (s.health == SensorHealth::kHealthy &&
      s.consecutive_rejections >= params_.rejections_to_fail) {
    fail(m.sensor, FailureReason::kInnovation, m.arrival_s);
  } else if (s.health == SensorHealth::kFailed &&
             s.consecutive_passes >= params_.passes_to_recover) {
    s.health = SensorHealth::kHealthy;
    s.reason = FailureReason::kNone;
    events_.push_back({m.arrival_s, m.sensor, SensorEvent::Kind::kRecovered, FailureReason::kNone});
    if (active_ < 0) activate_best(m.arrival_s);
  }
  if (m.sensor != active_ || !pass || s.health != SensorHealth::kHealthy) return;

  ++s.accepted;
  const Eigen::Matrix<double, 15, 1> correction = ph * weighted;
  // P ← P − K·S·Kᵀ with K = P·Hᵀ·S⁻¹, i.e. P − (P·Hᵀ)·S⁻¹·(P·Hᵀ)ᵀ.
  const Eigen::Matrix<double, 6, 15> gain_t = solver.solve(ph.transpose());
  covariance_ -= ph * gain_t;
  covariance_ = 0.5 * (covariance_ + covariance_.transpose()).eval();
  state_.position += correction.segment<3>(0);
  state_.velocity += correction.segment<3>(3);
  state_.attitude = (state_.attitude * exp_rotation(correction.segment<3>(6))).normalized();
  accel_bias_ += correction.segment<3>(9);
  gyro_bias_ += correction.segment<3>(12);
}

}  // namespace mavnav::sim
