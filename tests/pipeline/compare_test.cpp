// The seeded comparison: same results for any thread count, and its rows aggregate its flights.
#include <gtest/gtest.h>

#include "mavnav/core/error.hpp"
#include "mavnav/pipeline/flight.hpp"
#include "mavnav/sim/mission.hpp"

namespace mavnav::pipeline {
namespace {

sim::Mission short_mission() {
  sim::Mission m = sim::make_task("t4.1");
  m.name = "short";
  m.settle_s = 2.0;
  m.waypoints = {{Eigen::Vector3d(4, 2, 3), 9.0, 0.0}, {Eigen::Vector3d(0, 0, 1.5), 9.0, 0.0}};
  return m;
}

ComparisonOptions options(int threads) {
  ComparisonOptions o;
  o.missions = {short_mission()};
  o.pipelines = {"mavnav", "classic"};
  o.seeds = {1, 2};
  o.threads = threads;
  return o;
}

TEST(Compare, IdenticalForAnyThreadCount) {
  const Comparison one = compare(options(1));
  const Comparison two = compare(options(2));
  ASSERT_EQ(one.flights.size(), 4u);
  ASSERT_EQ(two.flights.size(), 4u);
  for (std::size_t i = 0; i < one.flights.size(); ++i) {
    const FlightSummary& a = one.flights[i];
    const FlightSummary& b = two.flights[i];
    SCOPED_TRACE(a.pipeline + " seed " + std::to_string(a.seed));
    EXPECT_EQ(a.pipeline, b.pipeline);
    EXPECT_EQ(a.seed, b.seed);
    // Bit-identical: compared with ==, not a tolerance. Wall times are allowed to differ.
    EXPECT_EQ(a.points, b.points);
    EXPECT_EQ(a.total_settling_s, b.total_settling_s);
    EXPECT_EQ(a.position_rms_m, b.position_rms_m);
    EXPECT_EQ(a.energy_j, b.energy_j);
    EXPECT_EQ(a.transit_energy_j, b.transit_energy_j);
    EXPECT_EQ(a.collisions, b.collisions);
    EXPECT_EQ(a.min_clearance_m, b.min_clearance_m);
  }
  // Order: pipeline-major within the mission, then seed.
  EXPECT_EQ(one.flights[0].pipeline, "mavnav");
  EXPECT_EQ(one.flights[1].seed, 2u);
  EXPECT_EQ(one.flights[2].pipeline, "classic");
  // Seeds change the noise, hence the energy.
  EXPECT_NE(one.flights[0].energy_j, one.flights[1].energy_j);

  // A row is the mean / min / sum of its own flights.
  ASSERT_EQ(one.rows.size(), 2u);
  const ComparisonRow& row = one.rows[1];
  EXPECT_EQ(row.pipeline, "classic");
  EXPECT_EQ(row.task, "short");
  EXPECT_EQ(row.flights, 2);
  EXPECT_EQ(row.waypoints, 4);
  const FlightSummary& f0 = one.flights[2];
  const FlightSummary& f1 = one.flights[3];
  EXPECT_DOUBLE_EQ(row.mean_energy_j, (f0.energy_j + f1.energy_j) / 2);
  EXPECT_DOUBLE_EQ(row.min_points, std::min(f0.points, f1.points));
  EXPECT_EQ(row.settled, f0.settled + f1.settled);
}

TEST(Compare, RejectsBadOptions) {
  ComparisonOptions o = options(1);
  o.pipelines = {"mavnav", "magic"};
  EXPECT_THROW(compare(o), Error);
  o = options(0);
  EXPECT_THROW(compare(o), Error);
  o = options(1);
  o.seeds.clear();
  EXPECT_THROW(compare(o), Error);
}

}  // namespace
}  // namespace mavnav::pipeline
