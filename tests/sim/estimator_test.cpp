// Estimator checks in closed loop (plant + IMU + pose sensors + controller on the estimate).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mavnav/sim/controller.hpp"
#include "mavnav/sim/estimator.hpp"

namespace mavnav::sim {
namespace {

struct Flight {
  double rms_error = 0.0;
  double max_error_after = 0.0;  // after `judge_from_s`
  int active = 0;
  std::vector<SensorEvent> events;
  std::vector<SensorStatus> status;
};

// Hovers for `seconds` while circling slowly (1 m radius, 0.5 rad/s) so the filter sees motion.
Flight fly(std::vector<PoseSensorParams> sensors, double seconds, double judge_from_s,
           std::uint64_t seed) {
  const VehicleParams v;
  Multirotor body(v);
  RigidBodyState s;
  s.position = {0.0, 0.0, 2.0};
  body.reset(s, false);
  Imu imu(ImuParams{}, seed);
  std::vector<PoseSensor> poses;
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    poses.emplace_back(sensors[i], static_cast<int>(i), seed * 31 + i);
  }
  Estimator est(EstimatorParams{}, sensors, s);
  const LeeController c(v);
  const double dt = 1e-3;
  Flight f;
  double sum = 0.0;
  long n = 0;
  for (long k = 0; k < std::lround(seconds / dt); ++k) {
    const double t = k * dt;
    Setpoint sp;
    sp.position = {std::cos(0.5 * t) - 1.0, std::sin(0.5 * t), 2.0};
    sp.velocity = {-0.5 * std::sin(0.5 * t), 0.5 * std::cos(0.5 * t), 0.0};
    sp.acceleration = {-0.25 * std::cos(0.5 * t), -0.25 * std::sin(0.5 * t), 0.0};
    body.step(c.compute(est.state(), sp).rotor_speed_rad_s, Eigen::Vector3d::Zero(), dt);
    const double tn = (k + 1) * dt;
    est.predict(imu.measure(tn, body.specific_force_body(), body.state().body_rate, dt), dt);
    for (auto& p : poses) {
      if (auto m = p.poll(tn, body.state())) est.update(*m);
    }
    est.check_timeouts(tn);
    const double e = (est.state().position - body.state().position).norm();
    if (tn >= 2.0) {  // after the biases have converged
      sum += e * e;
      ++n;
    }
    if (tn >= judge_from_s) f.max_error_after = std::max(f.max_error_after, e);
  }
  f.rms_error = std::sqrt(sum / static_cast<double>(n));
  f.active = est.active_sensor();
  f.events = est.events();
  f.status = est.sensors();
  return f;
}

TEST(Estimator, FilteredErrorBeatsTheRawSensor) {
  // A raw fix has RMS error σ·√3 = 0.0173 m; fusing it with the IMU must do better.
  for (std::uint64_t seed : {1u, 2u}) {
    const Flight f = fly({PoseSensorParams{}}, 10.0, 2.0, seed);
    EXPECT_LT(f.rms_error, 0.01 * std::sqrt(3.0)) << "seed " << seed;
    EXPECT_LT(f.max_error_after, 0.05) << "seed " << seed;
    EXPECT_TRUE(f.events.empty()) << "a healthy sensor was declared failed, seed " << seed;
    // ~1000 fixes at the gate's 0.1 % false-alarm rate: about one rejection expected.
    EXPECT_LE(f.status[0].rejected, 10) << "seed " << seed;
  }
}

// Sensor 0 fails at 5 s in the given way; the filter must switch to sensor 1 and stay accurate.
Flight fail_primary(FailureKind kind, double magnitude) {
  std::vector<PoseSensorParams> sensors(2);
  sensors[0].failures.push_back({kind, 5.0, 1e9, magnitude});
  return fly(sensors, 8.0, 5.0, 7);
}

void expect_switched(const Flight& f, FailureReason reason, double by_s) {
  EXPECT_EQ(f.active, 1);
  ASSERT_GE(f.events.size(), 2u);
  EXPECT_EQ(f.events[0].sensor, 0);
  EXPECT_EQ(f.events[0].kind, SensorEvent::Kind::kFailed);
  EXPECT_EQ(f.events[0].reason, reason);
  EXPECT_GE(f.events[0].t_s, 5.0);
  EXPECT_LE(f.events[0].t_s, by_s);
  EXPECT_EQ(f.events[1].sensor, 1);
  EXPECT_EQ(f.events[1].kind, SensorEvent::Kind::kActivated);
  EXPECT_LT(f.max_error_after, 0.05);
}

TEST(Estimator, SwitchesOnFrozenOutput) {
  // The second frozen sample is bit-identical to the first: caught one period after the failure.
  expect_switched(fail_primary(FailureKind::kFrozen, 0.0), FailureReason::kFrozen, 5.05);
}

TEST(Estimator, SwitchesOnDropout) {
  // Silent for timeout_s = 0.1 s (+ delay and one period).
  expect_switched(fail_primary(FailureKind::kDropout, 0.0), FailureReason::kTimeout, 5.15);
}

TEST(Estimator, SwitchesOnGrowingBias) {
  // 2 m/s drift leaves the χ² gate (≈ 5σ ≈ 5 cm) within a few tens of ms.
  expect_switched(fail_primary(FailureKind::kGrowingBias, 2.0), FailureReason::kInnovation, 5.5);
}

TEST(Estimator, SwitchesOnNoiseBurst) {
  expect_switched(fail_primary(FailureKind::kNoiseBurst, 30.0), FailureReason::kInnovation, 6.0);
}

TEST(Estimator, FailedStandbyDoesNotDisturbTheActiveSensor) {
  std::vector<PoseSensorParams> sensors(2);
  sensors[1].failures.push_back({FailureKind::kGrowingBias, 3.0, 1e9, 2.0});
  const Flight f = fly(sensors, 6.0, 3.0, 3);
  EXPECT_EQ(f.active, 0);
  ASSERT_EQ(f.events.size(), 1u);
  EXPECT_EQ(f.events[0].sensor, 1);
  EXPECT_LT(f.max_error_after, 0.05);
}

TEST(Estimator, RecoversAfterADropoutOfTheOnlySensor) {
  std::vector<PoseSensorParams> sensors(1);
  sensors[0].failures.push_back({FailureKind::kDropout, 3.0, 3.5, 0.0});
  const Flight f = fly(sensors, 8.0, 6.0, 5);
  // Failed by timeout, re-admitted after passes_to_recover = 100 good fixes (1 s), active again.
  ASSERT_EQ(f.events.size(), 3u);
  EXPECT_EQ(f.events[0].reason, FailureReason::kTimeout);
  EXPECT_EQ(f.events[1].kind, SensorEvent::Kind::kRecovered);
  EXPECT_NEAR(f.events[1].t_s, 4.5, 0.05);
  EXPECT_EQ(f.events[2].kind, SensorEvent::Kind::kActivated);
  EXPECT_EQ(f.active, 0);
  EXPECT_LT(f.max_error_after, 0.05);
}

}  // namespace
}  // namespace mavnav::sim
