// MavnavPipeline in open space: a one-segment path is flown on the envelope profile
// (traj::straight_leg_trajectory), which must arrive sooner than minimum snap with the same
// vehicle, end exactly on the goal and never leave the segment; a path that bends keeps minimum
// snap.
#include <gtest/gtest.h>

#include <memory>

#include "mavnav/map/distance_field.hpp"
#include "mavnav/pipeline/pipelines.hpp"
#include "mavnav/sim/mission.hpp"

namespace mavnav::pipeline {
namespace {

double leg_end_time(const sim::Leg& leg, const Eigen::Vector3d& goal) {
  // First time the reference is within 1 mm of the goal (scanned at 1 ms).
  const auto steps = static_cast<long>((leg.duration_s + 1e-9) / 1e-3);
  for (long step = 0; step <= steps; ++step) {
    const double t = static_cast<double>(step) * 1e-3;
    if ((leg.reference(t).position - goal).norm() < 1e-3) return t;
  }
  return 1e9;
}

TEST(StraightLegPipeline, OpenSpaceLegIsFasterThanMinimumSnapAndStaysOnTheSegment) {
  const sim::Mission m = sim::make_task("t4.1");
  const map::VoxelGrid grid = empty_world(m);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  PipelineOptions options;
  options.radius_m = 0.6;
  options.max_speed_m_s = 10.0;
  options.max_acceleration_m_s2 = 8.0;
  options.max_segment_length_m = 6.0;
  options.terminal_time_constant_s = 0.85;
  const Eigen::Vector3d from(20, 0, 9);
  const Eigen::Vector3d to(20, 20, 1);
  options.straight_legs = false;
  MavnavPipeline snap(field, options);
  const auto snap_leg = snap.plan_leg(from, to, 0.0);
  options.straight_legs = true;
  MavnavPipeline straight(field, options);
  const auto straight_leg = straight.plan_leg(from, to, 0.0);
  ASSERT_TRUE(snap_leg && straight_leg);
  ASSERT_EQ(straight_leg->mode, sim::Leg::Mode::kTrajectory);
  EXPECT_EQ(straight.last_outcome(), "trajectory");
  const double snap_s = leg_end_time(*snap_leg, to);
  const double straight_s = leg_end_time(*straight_leg, to);
  EXPECT_LT(straight_s, 0.85 * snap_s) << straight_s << " vs " << snap_s;
  const Eigen::Vector3d u = (to - from).normalized();
  for (long step = 0; step <= static_cast<long>(straight_leg->duration_s / 0.01); ++step) {
    const double t = static_cast<double>(step) * 0.01;
    const Eigen::Vector3d rel = straight_leg->reference(t).position - from;
    EXPECT_LT((rel - rel.dot(u) * u).norm(), 1e-9) << t;
  }
  EXPECT_LT((straight_leg->reference(straight_leg->duration_s).position - to).norm(), 1e-6);
  EXPECT_LT(straight_leg->reference(straight_leg->duration_s).velocity.norm(), 1e-6);
}

TEST(StraightLegPipeline, BentPathKeepsMinimumSnap) {
  // A wall between start and goal: the path bends, so no single segment.
  map::VoxelGrid grid(map::Index3(40, 40, 16), 0.25, Eigen::Vector3d::Zero(),
                      map::VoxelState::kFree);
  for (int y = 0; y < 30; ++y) {
    for (int z = 0; z < 16; ++z) grid.set_state(map::Index3(20, y, z), map::VoxelState::kOccupied);
  }
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  PipelineOptions options;
  options.straight_legs = true;
  MavnavPipeline pipeline(field, options);
  const Eigen::Vector3d from(2, 2, 2);
  const Eigen::Vector3d to(8, 2, 2);
  const auto leg = pipeline.plan_leg(from, to, 0.0);
  ASSERT_TRUE(leg);
  ASSERT_EQ(leg->mode, sim::Leg::Mode::kTrajectory);
  // Somewhere the reference is far off the start–goal line (around the wall's end at y = 7.5).
  double off = 0.0;
  for (long step = 0; step <= static_cast<long>(leg->duration_s / 0.01); ++step) {
    const double t = static_cast<double>(step) * 0.01;
    off = std::max(off, std::abs(leg->reference(t).position.y() - 2.0));
  }
  EXPECT_GT(off, 4.0);
}

}  // namespace
}  // namespace mavnav::pipeline
