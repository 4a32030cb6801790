// Controller and reference checks: hover wrench, allocation inverse, step responses, min-jerk law.
#include <gtest/gtest.h>

#include <cmath>

#include "mavnav/sim/controller.hpp"

namespace mavnav::sim {
namespace {

TEST(Controller, MixerIsARightInverseOfTheAllocation) {
  const LeeController c{VehicleParams{}};
  EXPECT_LT((c.allocation() * c.mixer() - Eigen::Matrix4d::Identity()).norm(), 1e-9);
}

TEST(Controller, HoverAtSetpointCommandsHoverSpeed) {
  const VehicleParams v;
  const LeeController c(v);
  RigidBodyState s;
  s.position = {3.0, -1.0, 2.0};
  Setpoint sp;
  sp.position = s.position;
  const auto out = c.compute(s, sp);
  const double hover = std::sqrt(v.total_mass_kg() * 9.81 / (6 * v.thrust_coefficient));
  for (int i = 0; i < kRotorCount; ++i) EXPECT_NEAR(out.rotor_speed_rad_s[i], hover, 1e-6);
  EXPECT_FALSE(out.saturated);
}

TEST(Controller, SaturatesWithinRotorLimits) {
  const VehicleParams v;
  const LeeController c(v);
  RigidBodyState s;
  Setpoint sp;
  sp.position = {0.0, 0.0, 100.0};  // 100 m step up: demands far more than max thrust
  const auto out = c.compute(s, sp);
  EXPECT_TRUE(out.saturated);
  for (int i = 0; i < kRotorCount; ++i) {
    EXPECT_LE(out.rotor_speed_rad_s[i], v.max_rotor_speed_rad_s);
    EXPECT_GE(out.rotor_speed_rad_s[i], 0.0);
  }
}

// Closed loop on the true state, no sensors: the Lee gains give ω_n = √(6/1.53) ≈ 1.98 rad/s and
// ζ = 4.7/(2·√(6·1.53)) ≈ 0.78, i.e. ~2 % overshoot and 2 % settling in ~2.6 s for the linearised
// position loop.
struct StepResult {
  double overshoot = 0.0;
  double final_error = 0.0;
};

StepResult fly_step(const Eigen::Vector3d& step, double yaw = 0.0) {
  const VehicleParams v;
  Multirotor body(v);
  const LeeController c(v);
  RigidBodyState s;
  s.position = {0.0, 0.0, 5.0};
  body.reset(s, false);
  Setpoint sp;
  sp.position = s.position + step;
  sp.yaw_rad = yaw;
  StepResult r;
  const Eigen::Vector3d direction = step.normalized();
  for (int i = 0; i < 6000; ++i) {
    const auto out = c.compute(body.state(), sp);
    body.step(out.rotor_speed_rad_s, Eigen::Vector3d::Zero(), 1e-3);
    const double along = (body.state().position - s.position).dot(direction) - step.norm();
    r.overshoot = std::max(r.overshoot, along);
  }
  r.final_error = (body.state().position - sp.position).norm();
  return r;
}

TEST(Controller, HorizontalStepSettles) {
  const auto r = fly_step({1.0, 0.0, 0.0});
  EXPECT_LT(r.final_error, 0.01);
  EXPECT_LT(r.overshoot, 0.10);
}

TEST(Controller, VerticalStepSettles) {
  const auto r = fly_step({0.0, 0.0, 1.0});
  EXPECT_LT(r.final_error, 0.01);
  EXPECT_LT(r.overshoot, 0.10);
}

TEST(Controller, YawStepSettles) {
  const VehicleParams v;
  Multirotor body(v);
  const LeeController c(v);
  RigidBodyState s;
  s.position.z() = 5.0;
  body.reset(s, false);
  Setpoint sp;
  sp.position = s.position;
  sp.yaw_rad = 1.0;
  // RotorS' yaw gains are soft: ω_n = √(0.035/0.0977) ≈ 0.6 rad/s, ζ ≈ 0.21, so the error
  // decays as e^(−0.128·t); after 40 s it is below 1 % of the step.
  for (int i = 0; i < 40000; ++i) {
    body.step(c.compute(body.state(), sp).rotor_speed_rad_s, Eigen::Vector3d::Zero(), 1e-3);
  }
  const Eigen::Vector3d heading = body.state().attitude * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(std::atan2(heading.y(), heading.x()), 1.0, 0.02);
  EXPECT_LT((body.state().position - sp.position).norm(), 0.02);
}

TEST(Controller, JerkFeedForwardTurnsTheThrustAxis) {
  // Level hover, jerk ȷ = (1, 0, 0) m/s³: flatness gives ḃ3 = ȷ⊥/g and ω = b3 × ḃ3 = (0, 1/g, 0).
  const LeeController c{VehicleParams{}};
  RigidBodyState s;
  s.position = {0.0, 0.0, 2.0};
  Setpoint sp;
  sp.position = s.position;
  sp.jerk = {1.0, 0.0, 0.0};
  const auto out = c.compute(s, sp);
  EXPECT_LT((out.desired_body_rate - Eigen::Vector3d(0.0, 1.0 / 9.81, 0.0)).norm(), 1e-3);
  sp.jerk = Eigen::Vector3d::Zero();
  EXPECT_LT(c.compute(s, sp).desired_body_rate.norm(), 1e-12);
}

TEST(Controller, DragFeedForwardCancelsTheRotorDrag) {
  // Level, on the reference at 2 m/s along x: the command adds k_d·6·ω_h·v/m, ω_h the hover
  // speed √(m·g/(6·k_f)).
  const VehicleParams v;
  const LeeController c(v);
  RigidBodyState s;
  s.position = {0.0, 0.0, 2.0};
  s.velocity = {2.0, 0.0, 0.0};
  Setpoint sp;
  sp.position = s.position;
  sp.velocity = s.velocity;
  const double m = v.total_mass_kg();
  const double hover = std::sqrt(m * 9.81 / (6 * v.thrust_coefficient));
  const double expected = v.rotor_drag_coefficient * 6 * hover * 2.0 / m;
  EXPECT_NEAR(c.compute(s, sp).commanded_acceleration.x(), expected, 1e-3 * expected);
  LeeGains off;
  off.drag_feedforward = false;
  EXPECT_NEAR(LeeController(v, off).compute(s, sp).commanded_acceleration.x(), 0.0, 1e-12);

  // Closed loop at a constant 5 m/s: without the feed-forward the position loop must hold the
  // drag k_d·Σω·v ≈ 1.3 N itself, a lag of drag/k_p ≈ 0.2 m; with it the lag nearly vanishes.
  const auto lag = [&](bool feedforward) {
    LeeGains g;
    g.drag_feedforward = feedforward;
    const LeeController controller(v, g);
    Multirotor body(v);
    RigidBodyState start;
    start.position = {0.0, 0.0, 5.0};
    start.velocity = {5.0, 0.0, 0.0};
    body.reset(start, false);
    double t = 0.0;
    for (int i = 0; i < 8000; ++i, t += 1e-3) {
      Setpoint ref;
      ref.position = {5.0 * t, 0.0, 5.0};
      ref.velocity = {5.0, 0.0, 0.0};
      body.step(controller.compute(body.state(), ref).rotor_speed_rad_s, Eigen::Vector3d::Zero(),
                1e-3);
    }
    return 5.0 * t - body.state().position.x();
  };
  const double drag_n = v.rotor_drag_coefficient * 6 * hover * 5.0;
  EXPECT_NEAR(lag(false), drag_n / LeeGains{}.position.x(), 0.3 * drag_n / LeeGains{}.position.x());
  EXPECT_LT(std::abs(lag(true)), 0.02);
}

TEST(Controller, TiltClampFollowsTheGains) {
  // A 100 m horizontal step asks for far more than any clamp: the commanded thrust axis then
  // lies exactly on the clamp (tan θ = horizontal / vertical).
  const VehicleParams v;
  for (const double clamp_deg : {60.0, 65.0}) {
    LeeGains gains;
    gains.max_tilt_rad = clamp_deg * M_PI / 180.0;
    const LeeController c(v, gains);
    RigidBodyState s;
    Setpoint sp;
    sp.position = {100.0, 0.0, 0.0};
    const Eigen::Vector3d a = c.compute(s, sp).commanded_acceleration;
    EXPECT_NEAR(std::atan2(a.head<2>().norm(), a.z()), gains.max_tilt_rad, 1e-12) << clamp_deg;
  }
}

TEST(MinimumJerkLine, RestToRestWithPeakSpeedAtMidpoint) {
  const Eigen::Vector3d a(0, 0, 1), b(20, 0, 9);
  const double length = (b - a).norm();
  const MinimumJerkLine line(a, b, 5.0, 100.0);
  // Speed-limited: T = 1.875·L/v.
  EXPECT_NEAR(line.duration_s(), 1.875 * length / 5.0, 1e-12);
  const double t = line.duration_s();
  EXPECT_LT((line.at(0.0).position - a).norm(), 1e-12);
  EXPECT_LT((line.at(t).position - b).norm(), 1e-12);
  EXPECT_LT(line.at(t).velocity.norm(), 1e-12);
  EXPECT_LT(line.at(2 * t).acceleration.norm(), 1e-12);
  EXPECT_NEAR(line.at(0.5 * t).velocity.norm(), 5.0, 1e-9);
  EXPECT_LT((line.at(0.5 * t).position - 0.5 * (a + b)).norm(), 1e-12);
  // Acceleration-limited: T = √(10/√3 · L / a), peak at τ = ½ − √3/6.
  const MinimumJerkLine slow(a, b, 100.0, 2.0);
  EXPECT_NEAR(slow.duration_s(), std::sqrt(10.0 / std::sqrt(3.0) * length / 2.0), 1e-12);
  const double t_peak = (0.5 - std::sqrt(3.0) / 6.0) * slow.duration_s();
  EXPECT_NEAR(slow.at(t_peak).acceleration.norm(), 2.0, 1e-9);
}

TEST(MinimumJerkLine, VelocityIsTheDerivativeOfPosition) {
  const MinimumJerkLine line({1, 2, 3}, {-4, 0, 7}, 3.0, 2.0);
  const double h = 1e-6;
  for (double t : {0.3, 1.1, 2.0, 3.7}) {
    const Eigen::Vector3d numeric = (line.at(t + h).position - line.at(t - h).position) / (2 * h);
    EXPECT_LT((numeric - line.at(t).velocity).norm(), 1e-6);
    const Eigen::Vector3d accel = (line.at(t + h).velocity - line.at(t - h).velocity) / (2 * h);
    EXPECT_LT((accel - line.at(t).acceleration).norm(), 1e-5);
    const Eigen::Vector3d jerk =
        (line.at(t + h).acceleration - line.at(t - h).acceleration) / (2 * h);
    EXPECT_LT((jerk - line.at(t).jerk).norm(), 1e-4);
  }
}

}  // namespace
}  // namespace mavnav::sim
