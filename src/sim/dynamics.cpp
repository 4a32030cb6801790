#include "mavnav/sim/dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "mavnav/core/error.hpp"

namespace mavnav::sim {
namespace {

void check_vehicle(const VehicleParams& v) {
  if (v.rotor_count != kRotorCount || v.arm_angles_rad.size() != kRotorCount ||
      v.spin.size() != kRotorCount) {
    throw Error(ErrorKind::kBadInput, "vehicle '" + v.name + "': the simulator models exactly " +
                                          std::to_string(kRotorCount) + " rotors");
  }
  const bool positive = v.total_mass_kg() > 0 && v.inertia_kg_m2.minCoeff() > 0 &&
                        v.arm_length_m > 0 && v.thrust_coefficient > 0 &&
                        v.moment_coefficient > 0 && v.max_rotor_speed_rad_s > 0 &&
                        v.motor_time_constant_up_s > 0 && v.motor_time_constant_down_s > 0 &&
                        v.rotor_drag_coefficient >= 0;
  if (!positive || !v.inertia_kg_m2.allFinite()) {
    throw Error(ErrorKind::kBadInput, "vehicle '" + v.name + "': non-physical parameters");
  }
}

Eigen::Vector4d quaternion_rate(const Eigen::Quaterniond& q, const Eigen::Vector3d& body_rate) {
  // q̇ = ½ q ⊗ (0, ω), coefficients in Eigen's (x, y, z, w) order.
  const Eigen::Quaterniond product =
      q * Eigen::Quaterniond(0.0, body_rate.x(), body_rate.y(), body_rate.z());
  return 0.5 * product.coeffs();
}

Eigen::Quaterniond advanced(const Eigen::Quaterniond& q, const Eigen::Vector4d& rate, double h) {
  Eigen::Quaterniond out;
  out.coeffs() = q.coeffs() + h * rate;
  out.normalize();
  return out;
}

}  // namespace

Eigen::Matrix<double, 4, kRotorCount> allocation_matrix(const VehicleParams& v) {
  check_vehicle(v);
  Eigen::Matrix<double, 4, kRotorCount> a;
  for (int i = 0; i < kRotorCount; ++i) {
    const double angle = v.arm_angles_rad[static_cast<std::size_t>(i)];
    const double spin = v.spin[static_cast<std::size_t>(i)];
    a(0, i) = v.arm_length_m * std::sin(angle) * v.thrust_coefficient;
    a(1, i) = -v.arm_length_m * std::cos(angle) * v.thrust_coefficient;
    // A counter-clockwise rotor (spin +1) is dragged clockwise by the air; the body feels it.
    a(2, i) = -spin * v.moment_coefficient * v.thrust_coefficient;
    a(3, i) = v.thrust_coefficient;
  }
  return a;
}

double hover_rotor_speed(const VehicleParams& v) {
  return std::sqrt(v.total_mass_kg() * kGravity / (v.rotor_count * v.thrust_coefficient));
}

Wind::Wind(const WindParams& params, std::uint64_t seed) : params_(params), noise_(seed) {
  if (!params.mean_m_s.allFinite() || !std::isfinite(params.gust_sigma_m_s) ||
      params.gust_sigma_m_s < 0 || !(params.gust_time_constant_s > 0)) {
    throw Error(ErrorKind::kBadInput, "wind: mean must be finite, gust sigma ≥ 0, time const > 0");
  }
  if (params_.gust_sigma_m_s > 0) gust_ = params_.gust_sigma_m_s * noise_.vector3();
}

void Wind::step(double dt) {
  if (params_.gust_sigma_m_s <= 0) return;
  // Exact OU update keeps the stationary variance at σ² for any step.
  const double decay = std::exp(-dt / params_.gust_time_constant_s);
  const double spread = params_.gust_sigma_m_s * std::sqrt(1.0 - decay * decay);
  gust_ = decay * gust_ + spread * noise_.vector3();
}

Multirotor::Multirotor(const VehicleParams& vehicle)
    : vehicle_(vehicle),
      mass_(vehicle.total_mass_kg()),
      inertia_(vehicle.inertia_kg_m2),
      allocation_(allocation_matrix(vehicle)) {}

void Multirotor::reset(const RigidBodyState& state, bool landed,
                       const std::optional<RotorVector>& rotor_speeds) {
  state_ = state;
  state_.attitude.normalize();
  landed_ = landed;
  if (landed) {
    state_.velocity.setZero();
    state_.body_rate.setZero();
    rotor_speed_.setZero();
  } else if (rotor_speeds) {
    rotor_speed_ = rotor_speeds->cwiseMax(0.0).cwiseMin(vehicle_.max_rotor_speed_rad_s);
  } else {
    rotor_speed_.setConstant(hover_rotor_speed(vehicle_));
  }
  const Eigen::Vector3d thrust_per_mass{0.0, 0.0, kGravity};
  specific_force_ = landed ? state_.attitude.conjugate() * thrust_per_mass : thrust_per_mass;
}

Eigen::Vector3d Multirotor::drag_body(const Eigen::Vector3d& air_velocity_body) const {
  return {-drag_per_air_speed_ * air_velocity_body.x(),
          -drag_per_air_speed_ * air_velocity_body.y(), 0.0};
}

Multirotor::Derivative Multirotor::derivative(const Eigen::Vector3d& velocity,
                                              const Eigen::Quaterniond& attitude,
                                              const Eigen::Vector3d& body_rate) const {
  const Eigen::Matrix3d rotation = attitude.toRotationMatrix();
  const Eigen::Vector3d air_body = rotation.transpose() * (velocity - wind_);
  Eigen::Vector3d force_body = drag_body(air_body);
  force_body.z() += thrust_;
  Derivative d;
  d.velocity = velocity;
  d.acceleration = rotation * force_body / mass_;
  d.acceleration.z() -= kGravity;
  d.attitude_rate = quaternion_rate(attitude, body_rate);
  const Eigen::Vector3d momentum = inertia_.cwiseProduct(body_rate);
  d.angular_acceleration = (torque_ - body_rate.cross(momentum)).cwiseQuotient(inertia_);
  return d;
}

void Multirotor::step(const RotorVector& commanded_speed, const Eigen::Vector3d& wind_world,
                      double dt) {
  const double up = 1.0 - std::exp(-dt / vehicle_.motor_time_constant_up_s);
  const double down = 1.0 - std::exp(-dt / vehicle_.motor_time_constant_down_s);
  for (int i = 0; i < kRotorCount; ++i) {
    const double target = std::clamp(commanded_speed[i], 0.0, vehicle_.max_rotor_speed_rad_s);
    const double gain = target > rotor_speed_[i] ? up : down;
    rotor_speed_[i] += gain * (target - rotor_speed_[i]);
  }
  const Eigen::Vector4d wrench = allocation_ * rotor_speed_.cwiseAbs2();
  torque_ = wrench.head<3>();
  thrust_ = wrench[3];
  drag_per_air_speed_ = vehicle_.rotor_drag_coefficient * rotor_speed_.cwiseAbs().sum();
  wind_ = wind_world;

  if (landed_) {
    const double lift = (state_.attitude * Eigen::Vector3d(0.0, 0.0, thrust_)).z();
    if (lift <= mass_ * kGravity) {
      specific_force_ = state_.attitude.conjugate() * Eigen::Vector3d(0.0, 0.0, kGravity);
      return;
    }
    landed_ = false;
  }

  const RigidBodyState& s = state_;
  const double h = 0.5 * dt;
  const Derivative k1 = derivative(s.velocity, s.attitude, s.body_rate);
  const Derivative k2 =
      derivative(s.velocity + h * k1.acceleration, advanced(s.attitude, k1.attitude_rate, h),
                 s.body_rate + h * k1.angular_acceleration);
  const Derivative k3 =
      derivative(s.velocity + h * k2.acceleration, advanced(s.attitude, k2.attitude_rate, h),
                 s.body_rate + h * k2.angular_acceleration);
  const Derivative k4 =
      derivative(s.velocity + dt * k3.acceleration, advanced(s.attitude, k3.attitude_rate, dt),
                 s.body_rate + dt * k3.angular_acceleration);
  const double w = dt / 6.0;
  state_.position += w * (k1.velocity + 2.0 * k2.velocity + 2.0 * k3.velocity + k4.velocity);
  state_.velocity +=
      w * (k1.acceleration + 2.0 * k2.acceleration + 2.0 * k3.acceleration + k4.acceleration);
  state_.attitude.coeffs() +=
      w * (k1.attitude_rate + 2.0 * k2.attitude_rate + 2.0 * k3.attitude_rate + k4.attitude_rate);
  state_.attitude.normalize();
  state_.body_rate += w * (k1.angular_acceleration + 2.0 * k2.angular_acceleration +
                           2.0 * k3.angular_acceleration + k4.angular_acceleration);

  const Eigen::Vector3d air_body = state_.attitude.conjugate() * (state_.velocity - wind_);
  specific_force_ = drag_body(air_body) / mass_;
  specific_force_.z() += thrust_ / mass_;
}

}  // namespace mavnav::sim
