// Plant checks against closed forms: hover, free fall, torque-free spin, rotor lag, allocation.
#include <gtest/gtest.h>

#include <cmath>

#include "mavnav/core/error.hpp"
#include "mavnav/sim/dynamics.hpp"

namespace mavnav::sim {
namespace {

TEST(Dynamics, HoverSpeedMatchesClosedForm) {
  const VehicleParams v;
  // m·g = 6·k_f·ω²  →  ω = √(1.53·9.81 / (6·8.54858e-6)).
  const double expected = std::sqrt(1.53 * 9.81 / (6 * 8.54858e-6));
  EXPECT_NEAR(hover_rotor_speed(v), expected, 1e-9);
  EXPECT_NEAR(hover_rotor_speed(v), 541.0, 1.0);  // RotorS' 548 uses its 1.568 kg controller mass
}

TEST(Dynamics, HoverIsAnEquilibrium) {
  const VehicleParams v;
  Multirotor body(v);
  RigidBodyState s;
  s.position = {1.0, 2.0, 3.0};
  body.reset(s, false);
  const RotorVector hover = RotorVector::Constant(hover_rotor_speed(v));
  for (int i = 0; i < 2000; ++i) body.step(hover, Eigen::Vector3d::Zero(), 1e-3);
  EXPECT_LT((body.state().position - s.position).norm(), 1e-7);  // rounding of ω² only
  EXPECT_LT(body.state().body_rate.norm(), 1e-9);
  // The accelerometer reads +g along body z.
  EXPECT_NEAR(body.specific_force_body().z(), 9.81, 1e-9);
}

TEST(Dynamics, FreeFallMatchesClosedForm) {
  const VehicleParams v;
  Multirotor body(v);
  RigidBodyState s;
  s.position = {0.0, 0.0, 100.0};
  s.velocity = {1.0, -2.0, 3.0};
  body.reset(s, false, RotorVector::Zero());
  const double t = 2.0;
  for (int i = 0; i < 2000; ++i) body.step(RotorVector::Zero(), Eigen::Vector3d::Zero(), 1e-3);
  const Eigen::Vector3d expected(1.0 * t, -2.0 * t, 100.0 + 3.0 * t - 0.5 * 9.81 * t * t);
  EXPECT_LT((body.state().position - expected).norm(), 1e-9);
  EXPECT_NEAR(body.state().velocity.z(), 3.0 - 9.81 * t, 1e-9);
  EXPECT_LT(body.specific_force_body().norm(), 1e-12);  // weightless
}

TEST(Dynamics, TorqueFreeSpinAboutPrincipalAxis) {
  Multirotor body{VehicleParams{}};
  RigidBodyState s;
  s.position.z() = 50.0;
  s.body_rate = {0.0, 0.0, 1.5};
  body.reset(s, false, RotorVector::Zero());
  for (int i = 0; i < 1000; ++i) body.step(RotorVector::Zero(), Eigen::Vector3d::Zero(), 1e-3);
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(1.5, Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(body.state().attitude.angularDistance(expected), 0.0, 1e-9);
  EXPECT_NEAR(body.state().body_rate.z(), 1.5, 1e-12);
}

TEST(Dynamics, RotorLagReachesOneTimeConstant) {
  const VehicleParams v;
  Multirotor body(v);
  RigidBodyState s;
  s.position.z() = 50.0;
  body.reset(s, false, RotorVector::Zero());
  const RotorVector command = RotorVector::Constant(600.0);
  // 0.0125 s spin-up constant: after 12.5 steps of 1 ms… use 25 steps of 0.5 ms.
  for (int i = 0; i < 25; ++i) body.step(command, Eigen::Vector3d::Zero(), 0.5e-3);
  EXPECT_NEAR(body.rotor_speeds()[0], 600.0 * (1.0 - std::exp(-1.0)), 1e-9);
  const RotorVector idle = RotorVector::Zero();
  const double from = body.rotor_speeds()[0];
  for (int i = 0; i < 50; ++i) body.step(idle, Eigen::Vector3d::Zero(), 0.5e-3);
  EXPECT_NEAR(body.rotor_speeds()[0], from * std::exp(-1.0), 1e-9);  // 0.025 s spin-down
}

TEST(Dynamics, LandedVehicleWaitsForLift) {
  const VehicleParams v;
  Multirotor body(v);
  RigidBodyState s;
  s.position = {0.0, 0.0, 0.18};
  body.reset(s, true);
  const RotorVector weak = RotorVector::Constant(0.9 * hover_rotor_speed(v));
  for (int i = 0; i < 500; ++i) body.step(weak, Eigen::Vector3d::Zero(), 1e-3);
  EXPECT_TRUE(body.landed());
  EXPECT_EQ(body.state().position, s.position);
  const RotorVector strong = RotorVector::Constant(1.1 * hover_rotor_speed(v));
  for (int i = 0; i < 500; ++i) body.step(strong, Eigen::Vector3d::Zero(), 1e-3);
  EXPECT_FALSE(body.landed());
  EXPECT_GT(body.state().position.z(), 0.2);
}

TEST(Dynamics, AllocationOfOneRotorByHand) {
  const VehicleParams v;
  const auto a = allocation_matrix(v);
  // Rotor 2 sits on +y (90°) and spins clockwise: roll torque +l·k_f, no pitch, yaw +k_m·k_f.
  EXPECT_NEAR(a(0, 1), 0.215 * 8.54858e-6, 1e-15);
  EXPECT_NEAR(a(1, 1), 0.0, 1e-15);
  EXPECT_NEAR(a(2, 1), 0.016 * 8.54858e-6, 1e-15);
  EXPECT_NEAR(a(3, 1), 8.54858e-6, 1e-15);
  // Rotor 1 at 30°: pitch torque −l·cos30°·k_f (it pushes the nose up).
  EXPECT_NEAR(a(1, 0), -0.215 * std::cos(M_PI / 6) * 8.54858e-6, 1e-15);
  // Equal speeds: no torque.
  EXPECT_LT((a * RotorVector::Ones()).head<3>().norm(), 1e-15);
}

TEST(Dynamics, BundledFireflyFileMatchesTheDefaults) {
  const VehicleParams file = load_vehicle(MAVNAV_SOURCE_DIR "/data/vehicles/firefly.yaml");
  const VehicleParams defaults;
  EXPECT_EQ(file.total_mass_kg(), defaults.total_mass_kg());
  EXPECT_EQ(file.inertia_kg_m2, defaults.inertia_kg_m2);
  EXPECT_EQ(file.arm_angles_rad, defaults.arm_angles_rad);
  EXPECT_EQ(file.spin, defaults.spin);
  EXPECT_EQ(allocation_matrix(file), allocation_matrix(defaults));
}

TEST(Dynamics, RejectsNonHexacopter) {
  VehicleParams v;
  v.rotor_count = 4;
  v.arm_angles_rad.resize(4);
  v.spin.resize(4);
  EXPECT_THROW(Multirotor{v}, Error);
}

TEST(Dynamics, DriftsWithTheWindAtRotorDragRate) {
  // Hovering in a steady 2 m/s wind: rotor drag k_d·Σω·(v − w) pulls the vehicle to the wind's
  // speed with time constant m / (k_d·6·ω_hover) (rotor speeds held at hover).
  const VehicleParams v;
  Multirotor body(v);
  RigidBodyState s;
  s.position.z() = 50.0;
  body.reset(s, false);
  const double w_hover = hover_rotor_speed(v);
  const RotorVector hover = RotorVector::Constant(w_hover);
  const Eigen::Vector3d wind(2.0, 0.0, 0.0);
  const double tau = v.total_mass_kg() / (v.rotor_drag_coefficient * 6 * w_hover);
  for (int i = 0; i < 1000; ++i) body.step(hover, wind, 1e-3);
  EXPECT_NEAR(body.state().velocity.x(), 2.0 * (1.0 - std::exp(-1.0 / tau)), 1e-6);
}

}  // namespace
}  // namespace mavnav::sim
