// The envelope profile along one straight segment: its limits against closed forms, its shape
// (on the segment, rest to rest, continuous acceleration and jerk) by dense sampling, its duration
// against the bang-bang bound of the same accelerations, and its clearance check.
#include <gtest/gtest.h>

#include <cmath>

#include "mavnav/core/error.hpp"
#include "mavnav/map/distance_field.hpp"
#include "mavnav/map/voxel_grid.hpp"
#include "mavnav/traj/straight_leg.hpp"

namespace mavnav::traj {
namespace {

constexpr double kStandardGravity = 9.81;  // m/s², written out rather than taken from the library
constexpr double kDeg = 0.017453292519943295;

StraightLegOptions no_drag() {
  StraightLegOptions o;
  o.drag_per_speed_s = 0.0;
  return o;
}

// Horizontal flight: tilt atan(a/g) ≤ θ gives a ≤ g·tan θ; thrust m·√(a² + g²) ≤ F gives
// a ≤ √((F/m)² − g²), F the accelerating or the braking share of the thrust. Straight up:
// a ≤ F/m − g; braking that climb the thrust eases off to its floor, 0.3·g. Straight down the
// other way round: accelerating at 0.7·g, braking at F_brake/m − g.
TEST(AlongPathLimits, ClosedFormsForHorizontalAndVertical) {
  StraightLegOptions o = no_drag();
  o.thrust_limit_fraction = 0.9;
  o.braking_thrust_limit_fraction = 0.8;
  const double f_over_m = o.vehicle.max_thrust_n() * 0.9 / o.vehicle.total_mass_kg();
  const double brake_f_over_m = o.vehicle.max_thrust_n() * 0.8 / o.vehicle.total_mass_kg();
  const AlongPathLimits h = along_path_limits(Eigen::Vector3d::UnitX(), 0.0, o);
  EXPECT_NEAR(h.accelerate_m_s2,
              std::min(kStandardGravity * std::tan(o.max_tilt_rad),
                       std::sqrt(f_over_m * f_over_m - kStandardGravity * kStandardGravity)),
              1e-6);
  EXPECT_NEAR(
      h.brake_m_s2,
      std::min(kStandardGravity * std::tan(o.max_tilt_rad),
               std::sqrt(brake_f_over_m * brake_f_over_m - kStandardGravity * kStandardGravity)),
      1e-6);
  const AlongPathLimits up = along_path_limits(Eigen::Vector3d::UnitZ(), 0.0, o);
  EXPECT_NEAR(up.accelerate_m_s2, f_over_m - kStandardGravity, 1e-6);
  EXPECT_NEAR(up.brake_m_s2, 0.7 * kStandardGravity, 1e-6);  // the thrust stays ≥ 0.3 of the weight
  const AlongPathLimits down = along_path_limits(-Eigen::Vector3d::UnitZ(), 0.0, o);
  EXPECT_NEAR(down.accelerate_m_s2, 0.7 * kStandardGravity, 1e-6);
  EXPECT_NEAR(down.brake_m_s2, brake_f_over_m - kStandardGravity, 1e-6);
  // Tight thrust binds before the tilt: 60° needs |f| = 2g horizontally.
  o.max_tilt_rad = 60.0 * kDeg;
  o.thrust_limit_fraction = 0.7;
  o.braking_thrust_limit_fraction = 0.7;
  const double tight = o.vehicle.max_thrust_n() * 0.7 / o.vehicle.total_mass_kg();
  EXPECT_NEAR(along_path_limits(Eigen::Vector3d::UnitY(), 0.0, o).accelerate_m_s2,
              std::sqrt(tight * tight - kStandardGravity * kStandardGravity), 1e-6);
  // Drag at speed v costs drag_per_speed·v of the accelerating limit, not of braking.
  o.drag_per_speed_s = 0.2;
  const AlongPathLimits dragged = along_path_limits(Eigen::Vector3d::UnitY(), 5.0, o);
  EXPECT_NEAR(dragged.accelerate_m_s2,
              std::sqrt(tight * tight - kStandardGravity * kStandardGravity) - 1.0, 1e-6);
  EXPECT_NEAR(dragged.brake_m_s2, std::sqrt(tight * tight - kStandardGravity * kStandardGravity),
              1e-6);
}

struct Flat {
  Eigen::Vector3d f;  // a + g·ẑ
  double body_rate;
};
Flat flat(const TrajectorySample& s) {
  const Eigen::Vector3d f = s.acceleration + Eigen::Vector3d(0, 0, kStandardGravity);
  const Eigen::Vector3d b3 = f.normalized();
  const Eigen::Vector3d jp = s.jerk - s.jerk.dot(b3) * b3;
  return {f, jp.norm() / f.norm()};
}

TEST(StraightLeg, RestToRestOnTheSegmentWithinTheEnvelope) {
  const StraightLegOptions o = no_drag();
  const double mass = o.vehicle.total_mass_kg();
  for (const auto& [a, b] :
       {std::pair{Eigen::Vector3d(20, 0, 9), Eigen::Vector3d(20, 20, 1)},
        std::pair{Eigen::Vector3d(20, 20, 1), Eigen::Vector3d(0, 20, 9)},
        std::pair{Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.3, 0.1, 1.2)},  // never cruises
        std::pair{Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(0, 0, 45)}}) {    // cruises
    const TrajectoryResult r = straight_leg_trajectory(a, b, nullptr, o);
    ASSERT_TRUE(r.ok()) << r.reason;
    const Trajectory& t = r.trajectory;
    const Eigen::Vector3d u = (b - a).normalized();
    EXPECT_LT((t.sample(0).position - a).norm(), 1e-12);
    EXPECT_LT((t.sample(t.duration()).position - b).norm(), 1e-9);
    EXPECT_LT(t.sample(t.duration()).velocity.norm(), 1e-9);
    EXPECT_LT(t.sample(t.duration()).acceleration.norm(), 1e-9);
    EXPECT_LT(t.sample(0).velocity.norm() + t.sample(0).acceleration.norm(), 1e-12);
    double progress = -1.0;
    Eigen::Vector3d last_acc = Eigen::Vector3d::Zero();
    Eigen::Vector3d last_jerk = Eigen::Vector3d::Zero();
    const double dt = 1e-4;
    const auto steps = static_cast<long>(t.duration() / dt);
    for (long step = 0; step <= steps; ++step) {
      const double time = static_cast<double>(step) * dt;
      const TrajectorySample s = t.sample(time);
      const Eigen::Vector3d rel = s.position - a;
      const double along = rel.dot(u);
      EXPECT_LT((rel - along * u).norm(), 1e-9) << "off the segment at " << time;
      EXPECT_GE(along, progress - 1e-12) << "moves backwards at " << time;
      progress = along;
      EXPECT_LE(s.velocity.norm(), o.max_speed_m_s * (1 + 1e-9));
      const Flat fl = flat(s);
      EXPECT_LE(mass * fl.f.norm(),
                o.vehicle.max_thrust_n() * o.thrust_limit_fraction * (1 + 1e-6));
      if (s.acceleration.dot(u) < 0.0) {
        EXPECT_LE(mass * fl.f.norm(),
                  o.vehicle.max_thrust_n() * o.braking_thrust_limit_fraction * (1 + 1e-6))
            << "braking at " << time;
      }
      EXPECT_LE(std::atan2(fl.f.head<2>().norm(), fl.f.z()), o.max_tilt_rad + 1e-6);
      EXPECT_LE(fl.body_rate, o.max_body_rate_rad_s * (1 + 1e-6));
      // Continuous acceleration and jerk: no jump between samples 0.1 ms apart (jerk ≤ 100 m/s³,
      // snap ≤ 10⁴ m/s⁴ here).
      if (time > 0.0) {
        EXPECT_LT((s.acceleration - last_acc).norm(), 0.02) << time;
        EXPECT_LT((s.jerk - last_jerk).norm(), 2.0) << time;
      }
      last_acc = s.acceleration;
      last_jerk = s.jerk;
    }
    // No faster than bang-bang with the same accelerations (without the speed limit), and not
    // slower than that plus every ramp and the cruise the speed limit forces.
    const double length = (b - a).norm();
    const AlongPathLimits l = along_path_limits(u, 0.0, o);
    const double bang = std::sqrt(2.0 * length * (1.0 / l.accelerate_m_s2 + 1.0 / l.brake_m_s2));
    EXPECT_GE(t.duration(), bang);
    const double with_speed_limit =
        std::max(bang, length / o.max_speed_m_s +
                           0.5 * o.max_speed_m_s * (1.0 / l.accelerate_m_s2 + 1.0 / l.brake_m_s2));
    EXPECT_LE(t.duration(), with_speed_limit + 1.0 + 2.0 * o.min_final_ramp_s) << length;
  }
}

// A 21.5 m leg of Task 4.1 descending with the defaults flies in well under minimum snap's
// 4.6 s (docs/traj.md) and near its own bang-bang bound.
TEST(StraightLeg, T41LegNearItsBound) {
  const StraightLegOptions o;
  const TrajectoryResult r = straight_leg_trajectory({20, 0, 9}, {20, 20, 1}, nullptr, o);
  ASSERT_TRUE(r.ok());
  EXPECT_GE(r.trajectory.duration(), r.metrics.lower_bound_s);
  EXPECT_LT(r.trajectory.duration(), r.metrics.lower_bound_s + 1.0);
  EXPECT_LT(r.trajectory.duration(), 4.0);
}

TEST(StraightLeg, ClearanceOfTheSegmentIsChecked) {
  map::VoxelGrid grid(map::Index3(40, 40, 20), 0.25, Eigen::Vector3d::Zero(),
                      map::VoxelState::kFree);
  // A pillar at x, y ∈ [5, 5.25), all heights.
  for (int z = 0; z < 20; ++z) grid.set_state(map::Index3(20, 20, z), map::VoxelState::kOccupied);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  StraightLegOptions o;
  o.clearance_radius_m = 0.5;
  // Passes 1.125 m beside the pillar's face: ok, and the reported clearance is the segment's.
  const TrajectoryResult ok = straight_leg_trajectory({1, 6.375, 2.5}, {9, 6.375, 2.5}, &field, o);
  ASSERT_TRUE(ok.ok()) << ok.reason;
  EXPECT_GE(ok.metrics.min_clearance_m, 0.5);
  EXPECT_LE(ok.metrics.min_clearance_m, 1.125 + 1e-9);
  // Through the pillar: refused, no trajectory.
  const TrajectoryResult hit = straight_leg_trajectory({1, 5.1, 2.5}, {9, 5.1, 2.5}, &field, o);
  EXPECT_EQ(hit.status, TrajectoryStatus::kClearanceFailed);
  EXPECT_TRUE(hit.trajectory.empty());
}

TEST(StraightLeg, DegenerateAndBadInput) {
  const TrajectoryResult still = straight_leg_trajectory({1, 2, 3}, {1, 2, 3}, nullptr, {});
  ASSERT_TRUE(still.ok());
  EXPECT_EQ(still.trajectory.duration(), 0.0);
  EXPECT_LT((still.trajectory.sample(1.0).position - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  StraightLegOptions weak;
  weak.thrust_limit_fraction = 0.4;  // below the weight (36.0 N · 0.4 = 14.4 N < 15.0 N)
  EXPECT_EQ(straight_leg_trajectory({0, 0, 1}, {5, 0, 1}, nullptr, weak).status,
            TrajectoryStatus::kInfeasible);
  StraightLegOptions bad;
  bad.min_ramp_s = 0.0;
  EXPECT_THROW((void)straight_leg_trajectory({0, 0, 1}, {5, 0, 1}, nullptr, bad), Error);
  bad = {};
  bad.braking_thrust_limit_fraction = 0.0;
  EXPECT_THROW((void)straight_leg_trajectory({0, 0, 1}, {5, 0, 1}, nullptr, bad), Error);
  bad = {};
  bad.max_tilt_rad = 2.0;
  EXPECT_THROW((void)straight_leg_trajectory({0, 0, 1}, {5, 0, 1}, nullptr, bad), Error);
  EXPECT_THROW((void)straight_leg_trajectory({0, 0, NAN}, {5, 0, 1}, nullptr, {}), Error);
}

TEST(StraightLeg, Deterministic) {
  const auto a = straight_leg_trajectory({20, 20, 1}, {0, 20, 9}, nullptr, {});
  const auto b = straight_leg_trajectory({20, 20, 1}, {0, 20, 9}, nullptr, {});
  EXPECT_EQ(a.trajectory.normalised_coefficients(), b.trajectory.normalised_coefficients());
  EXPECT_EQ(a.trajectory.segment_durations(), b.trajectory.segment_durations());
}

}  // namespace
}  // namespace mavnav::traj
