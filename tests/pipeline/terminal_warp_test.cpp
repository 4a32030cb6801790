// The terminal time warp: its closed-form clock against a direct integration of dσ/dt =
// tanh((T − σ)/U), and its setpoints against finite differences of the warped position.
#include <gtest/gtest.h>

#include <cmath>

#include "mavnav/core/error.hpp"
#include "mavnav/pipeline/pipelines.hpp"
#include "mavnav/traj/min_snap.hpp"

namespace mavnav::pipeline {
namespace {

TEST(TerminalWarp, ClockMatchesTheIntegratedOde) {
  const double duration = 4.0;
  const double constant = 0.85;
  const TerminalWarp warp(duration, constant);
  // RK4 on dσ/dt = tanh((T − σ)/U) from σ(0) = 0, step 1e-4 s.
  double sigma = 0.0;
  const double h = 1e-4;
  const auto f = [&](double s) { return std::tanh((duration - s) / constant); };
  for (int i = 1; i <= 80000; ++i) {
    const double k1 = f(sigma);
    const double k2 = f(sigma + 0.5 * h * k1);
    const double k3 = f(sigma + 0.5 * h * k2);
    const double k4 = f(sigma + h * k3);
    sigma += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    if (i % 5000 == 0) {
      EXPECT_NEAR(warp.clock(i * h), sigma, 1e-9) << i * h;
    }
  }
  EXPECT_EQ(warp.clock(0.0), 0.0);
  // Holds once T − σ < 1 µs: t = U·(ln sinh(T/U) − ln sinh(1e-6/U)).
  const double expected =
      constant * (std::log(std::sinh(duration / constant)) - std::log(std::sinh(1e-6 / constant)));
  EXPECT_NEAR(warp.duration_s(), expected, 1e-9);
  EXPECT_NEAR(warp.clock(warp.duration_s()), duration, 1.1e-6);
  // Long legs: no overflow of sinh(T/U).
  const TerminalWarp long_leg(2000.0, 0.5);
  EXPECT_TRUE(std::isfinite(long_leg.duration_s()));
  EXPECT_NEAR(long_leg.clock(100.0), 100.0, 1e-9);  // still in real time far from the end
  EXPECT_GT(long_leg.duration_s(), 2000.0);
}

TEST(TerminalWarp, OffIsTheIdentity) {
  const TerminalWarp off(3.0, 0.0);
  EXPECT_FALSE(off.enabled());
  EXPECT_EQ(off.duration_s(), 3.0);
  EXPECT_EQ(off.clock(1.25), 1.25);
  EXPECT_EQ(off.clock(7.0), 3.0);
  EXPECT_THROW(TerminalWarp(-1.0, 0.5), Error);
  EXPECT_THROW(TerminalWarp(1.0, std::nan("")), Error);
}

TEST(TerminalWarp, SetpointDerivativesAreThoseOfTheWarpedPosition) {
  const traj::TrajectoryResult r =
      traj::generate_trajectory({{0, 0, 1}, {6, 2, 4}, {9, -1, 2}}, nullptr, {});
  ASSERT_TRUE(r.ok()) << r.reason;
  const TerminalWarp warp(r.trajectory.duration(), 0.85);
  const double h = 1e-5;
  for (double t = 0.05; t < warp.duration_s() - 0.1; t += 0.37) {
    const sim::Setpoint a = warp.setpoint(r.trajectory, t - h);
    const sim::Setpoint b = warp.setpoint(r.trajectory, t);
    const sim::Setpoint c = warp.setpoint(r.trajectory, t + h);
    EXPECT_LT(((c.position - a.position) / (2 * h) - b.velocity).norm(), 1e-5) << t;
    EXPECT_LT(((c.velocity - a.velocity) / (2 * h) - b.acceleration).norm(), 1e-4) << t;
    EXPECT_LT(((c.acceleration - a.acceleration) / (2 * h) - b.jerk).norm(), 1e-3) << t;
  }
  // Same path: every warped position is the trajectory's position at the warped clock, and the
  // speed never exceeds the unwarped speed there (σ' = tanh < 1).
  for (double t = 0.0; t < warp.duration_s(); t += 0.1) {
    const traj::TrajectorySample s = r.trajectory.sample(warp.clock(t));
    const sim::Setpoint sp = warp.setpoint(r.trajectory, t);
    EXPECT_LT((sp.position - s.position).norm(), 1e-12);
    EXPECT_LE(sp.velocity.norm(), s.velocity.norm() + 1e-12);
  }
  const sim::Setpoint end = warp.setpoint(r.trajectory, warp.duration_s() + 5.0);
  EXPECT_LT((end.position - Eigen::Vector3d(9, -1, 2)).norm(), 1e-9);
  EXPECT_LT(end.velocity.norm(), 1e-9);
}

}  // namespace
}  // namespace mavnav::pipeline
