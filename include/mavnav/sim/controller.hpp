// Flight control: what the vehicle should do at time t (Setpoint, Reference) and how it does it
// (the geometric tracking controller of Lee, Leok & McClamroch, "Geometric tracking control of a
// quadrotor UAV on SE(3)", CDC 2010, as implemented by RotorS' lee_position_controller).
//
// The controller maps the estimated state and a setpoint to rotor speeds:
//   a_cmd = a_ref + g·e3 − (k_p∘e_p + k_v∘e_v)/m      (world; RotorS' gains are in N/m, N·s/m)
//   b3_d = a_cmd/|a_cmd|, b1 from the reference yaw, e_R = ½(R_dᵀR − RᵀR_d)^∨,
//   α = −k_R∘e_R − k_ω∘e_ω (gains normalised by the inertia, as RotorS) + J⁻¹(ω × Jω),
//   thrust = m·a_cmd·b3 ;
// then allocates [J·α; thrust] to squared rotor speeds with the pseudo-inverse of the hexacopter's
// allocation matrix. Differences from RotorS, both for safety: a_cmd's tilt is limited
// (`max_tilt_rad`), and when a rotor would leave [0, ω_max] the yaw torque is given up first,
// then each rotor is clamped.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <functional>

#include "mavnav/core/vehicle.hpp"
#include "mavnav/sim/dynamics.hpp"

namespace mavnav::sim {

struct Setpoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // world, m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // world, m/s
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // world, m/s²
  // world, m/s³: turns the thrust axis ahead of the acceleration (flatness feed-forward of the
  // body rate), so the attitude loop does not lag a fast trajectory.
  Eigen::Vector3d jerk = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
  // How much of LeeGains' hover gains the reference allows at its end, 0–1: 1 on mavnav's
  // one-segment legs (their 1.75 s terminal glide arrives slowly). Faster arrivals keep the full
  // gains, 0: their in-ball transient needs the damping (t4.3's minimum-snap legs lost accuracy
  // points with them). run_mission scales it down in wind (see LeeGains::hover_max_integral).
  double soft_hover = 0.0;
};

// The desired state as a function of the time since the leg started (s). After its end a
// reference should keep returning its final, resting setpoint.
using Reference = std::function<Setpoint(double t_since_start_s)>;

// Straight line from `from` to `to` with a minimum-jerk time law s(τ) = 10τ³ − 15τ⁴ + 6τ⁵,
// τ = t/T, T the shortest duration keeping the peak speed (1.875·L/T) and peak acceleration
// (5.7735·L/T²) within the limits. Rest to rest; constant yaw.
class MinimumJerkLine {
 public:
  // Throws mavnav::Error on non-finite points or non-positive limits.
  MinimumJerkLine(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double max_speed_m_s,
                  double max_accel_m_s2, double yaw_rad = 0.0);
  [[nodiscard]] Setpoint at(double t_s) const;
  [[nodiscard]] double duration_s() const { return duration_s_; }

 private:
  Eigen::Vector3d from_;
  Eigen::Vector3d delta_;
  double duration_s_;
  double yaw_rad_;
};

struct LeeGains {
  Eigen::Vector3d position{6.0, 6.0, 6.0};  // N/m
  Eigen::Vector3d velocity{4.7, 4.7, 4.7};  // N·s/m
  Eigen::Vector3d attitude{3.0, 3.0, 0.035};
  Eigen::Vector3d angular_rate{0.52, 0.52, 0.025};
  double max_tilt_rad = 1.0471975511965976;  // 60°
  // Cancels the rotor drag the reference velocity will meet (k_d·Σω·v⊥, in the rotor plane):
  // at 8 m/s it is ≈ 1.4 m/s², which the position loop would otherwise absorb as a 0.35 m lag
  // that unwinds into an overshoot when the trajectory stops.
  bool drag_feedforward = true;
  // Integral of the position error (N/(m·s)), for steady disturbances the model lacks: wind (the
  // rotor drag of the air's velocity) and mass or thrust errors. 0 = off (RotorS has none). With
  // the position and velocity gains above, the linearised loop's poles are −1.44 ± 1.14i and
  // −0.19 rad/s at 1 N/(m·s) (what `fly` uses for mavnav), −0.97 ± 0.89i and −1.14 at 3.
  // PositionIntegrator keeps the state.
  Eigen::Vector3d position_integral{0.0, 0.0, 0.0};
  // Anti-windup: the integral's acceleration is clamped to this norm (m/s²; 5 m/s of wind is
  // ≈ 0.85 m/s² of drag at hover) and frozen while the reference moves faster than
  // integral_max_reference_speed_m_s (a trajectory's tracking lag is no disturbance), while the
  // estimate is farther than integral_max_error_m from the setpoint, and while the last command
  // saturated (tilt clamp or a rotor limit).
  double integral_max_acceleration_m_s2 = 2.0;
  double integral_max_reference_speed_m_s = 0.3;
  double integral_max_error_m = 1.0;
  // Hover gains (N/m, N·s/m; x and y): at rest inside the settling ball, for setpoints with
  // Setpoint::soft_hover, the position loop softens to these. At hover the tilt command's noise is
  // the velocity estimate's times k_v, and the attitude loop turns it into body rate — the judge's
  // angular-rate floor (≈ 0.018 rad/s with the gains above, ≈ 0.011 at 3.5/3.5; docs/sim.md). The
  // share of the hover gains grows from 0 at hover_radius_m (error) or
  // hover_max_reference_speed_m_s (reference speed) to 1 at half of either, so the gains change
  // smoothly. 0 = off.
  double hover_position_xy = 0.0;
  double hover_velocity_xy = 0.0;
  double hover_radius_m = 0.15;
  double hover_max_reference_speed_m_s = 0.1;
  // In wind the gusts need the stiff loop (3 m/s: 78/80 settled with the hover gains, all without):
  // run_mission scales Setpoint::soft_hover by the same ramp on the integral's acceleration
  // (the steady drag it learned), full hover gains below half of this, none above it. 0.2 m/s²
  // is the drag of ≈ 1.2 m/s of wind.
  double hover_max_integral_m_s2 = 0.2;
};

struct ControlOutput {
  RotorVector rotor_speed_rad_s = RotorVector::Zero();
  Eigen::Vector3d commanded_acceleration = Eigen::Vector3d::Zero();  // a_cmd, world
  double thrust_n = 0.0;
  // Body rate the attitude loop tracks (body frame): jerk feed-forward plus yaw rate.
  Eigen::Vector3d desired_body_rate = Eigen::Vector3d::Zero();
  bool saturated = false;     // a rotor left [0, ω_max] (or the yaw torque was cut)
  bool tilt_limited = false;  // a_cmd was shrunk to the tilt clamp
};

class LeeController {
 public:
  explicit LeeController(const VehicleParams& vehicle, const LeeGains& gains = {});

  // `extra_acceleration` (world, m/s²) is added to a_cmd: the safeguard's obstacle repulsion.
  [[nodiscard]] ControlOutput compute(
      const RigidBodyState& estimate, const Setpoint& setpoint,
      const Eigen::Vector3d& extra_acceleration = Eigen::Vector3d::Zero()) const;

  // Maps [torque (N·m); thrust (N)] to squared rotor speeds (right inverse of the allocation).
  [[nodiscard]] const Eigen::Matrix<double, kRotorCount, 4>& mixer() const { return mixer_; }
  [[nodiscard]] const Eigen::Matrix<double, 4, kRotorCount>& allocation() const {
    return allocation_;
  }

 private:
  VehicleParams vehicle_;
  LeeGains gains_;
  double mass_;
  Eigen::Vector3d inertia_;
  Eigen::Vector3d attitude_gain_;  // normalised by inertia
  Eigen::Vector3d rate_gain_;
  Eigen::Matrix<double, 4, kRotorCount> allocation_;
  Eigen::Matrix<double, kRotorCount, 4> mixer_;
};

// The integral part of the position loop (LeeGains::position_integral), kept outside the
// stateless controller: update() after each control step with what was commanded, and pass
// acceleration() as (part of) the controller's extra acceleration. Because the rotor drag is
// linear in the air-relative velocity, the integral learned at hover (k_d·Σω·wind) is also the
// wind's share during a leg, while the drag feed-forward covers the reference velocity's share:
// freezing it while the reference moves loses nothing.
class PositionIntegrator {
 public:
  PositionIntegrator(const LeeGains& gains, double mass_kg);
  void update(const RigidBodyState& estimate, const Setpoint& setpoint,
              const ControlOutput& applied, double dt_s);
  // World, m/s²: −k_i∘∫e_p dt / m, clamped.
  [[nodiscard]] Eigen::Vector3d acceleration() const { return acceleration_; }
  [[nodiscard]] bool enabled() const { return enabled_; }
  // The share of Setpoint::soft_hover the learned wind allows (LeeGains::hover_max_integral_m_s2):
  // 1 below half of that drag, 0 above it — in wind the gusts need the stiff loop.
  [[nodiscard]] double hover_share() const {
    const double wind = acceleration_.norm() / gains_.hover_max_integral_m_s2;
    return std::clamp(2.0 * (1.0 - wind), 0.0, 1.0);
  }

 private:
  LeeGains gains_;
  double mass_kg_;
  bool enabled_;
  Eigen::Vector3d acceleration_ = Eigen::Vector3d::Zero();
};

}  // namespace mavnav::sim
