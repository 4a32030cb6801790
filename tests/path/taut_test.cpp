#include "mavnav/path/taut.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mavnav/core/random.hpp"
#include "mavnav/map/generate.hpp"
#include "mavnav/plan/planner.hpp"
#include "test_support.hpp"

namespace mavnav::path {
namespace {

using map::Index3;

double polyline_length_of(const Path& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

// Exact distance from p to the axis-aligned cube of voxel v (0 inside).
double cube_distance(const map::VoxelGrid& grid, const Index3& v, const Eigen::Vector3d& p) {
  const Eigen::Vector3d lo = grid.bounds_min() + v.cast<double>() * grid.resolution();
  const Eigen::Vector3d hi = lo + Eigen::Vector3d::Constant(grid.resolution());
  return (lo - p).cwiseMax(p - hi).cwiseMax(0.0).norm();
}

// Brute force, independent of the distance field: the exact distance from p to the nearest
// blocked voxel cube, and (everything outside the grid is blocked under kOccupied) to the outside.
double brute_clearance(const map::VoxelGrid& grid, const Eigen::Vector3d& p) {
  const Eigen::Vector3d lo = grid.bounds_min();
  const Eigen::Vector3d hi = grid.bounds_max();
  double best = std::min((p - lo).minCoeff(), (hi - p).minCoeff());
  if (best < 0.0) return 0.0;
  const Index3 size = grid.size();
  for (int z = 0; z < size.z(); ++z) {
    for (int y = 0; y < size.y(); ++y) {
      for (int x = 0; x < size.x(); ++x) {
        const Index3 v(x, y, z);
        if (grid.state(v) == map::VoxelState::kFree) continue;
        best = std::min(best, cube_distance(grid, v, p));
      }
    }
  }
  return best;
}

// The lowest brute-force clearance over samples every res/20 along the path.
double brute_min_clearance(const map::VoxelGrid& grid, const Path& path) {
  double lowest = std::numeric_limits<double>::infinity();
  const double spacing = grid.resolution() / 20.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const int samples =
        std::max(1, static_cast<int>(std::ceil((path[i] - path[i - 1]).norm() / spacing)));
    for (int s = 0; s <= samples; ++s) {
      const Eigen::Vector3d q =
          path[i - 1] + (path[i] - path[i - 1]) * (static_cast<double>(s) / samples);
      lowest = std::min(lowest, brute_clearance(grid, q));
    }
  }
  return lowest;
}

TEST(Taut, KeepsTrivialPathsAndStraightLines) {
  const map::VoxelGrid grid(Index3(20, 20, 20), 0.25, Eigen::Vector3d::Zero(),
                            map::VoxelState::kFree);
  const map::DistanceField field(grid, map::UnknownPolicy::kFree);
  const Path two{{1, 1, 1}, {4, 4, 4}};
  EXPECT_EQ(tauten(two, field, 0.5).path, two);
  // In free space every interior vertex is redundant.
  const Path bent{{1, 1, 1}, {3, 1, 1}, {3, 3, 1}, {4, 4, 4}};
  const TautResult r = tauten(bent, field, 0.5);
  EXPECT_EQ(r.path, Path({{1, 1, 1}, {4, 4, 4}}));
  EXPECT_EQ(r.removed, 2);
  EXPECT_FALSE(r.budget_exhausted);
}

// Shortest path in the plane around two convex corners at distance r: S to a circle of radius r
// about corner C1 (tangent), the arc, a straight run of `flat` m at offset r beside the face, the
// arc about C2 and the tangent to G — S and G mirror images. `along` and `across` are the offsets
// of C1 from S (along the run and toward the obstacle's side).
double wrap_length(double along, double across, double flat, double r) {
  const double d = std::hypot(along, across);
  const double wrap = std::atan2(across, along) + std::asin(r / d);  // turn at each corner
  return 2.0 * std::sqrt(d * d - r * r) + flat + 2.0 * r * wrap;
}

// A 1 × 2 m box spanning the whole height of a closed room (outside the grid counts as occupied,
// so floor and ceiling bound the path): the shortest path at radius r is planar and wraps two
// vertical edges. Start and goal sit on voxel centres.
struct BoxRoom {
  double res;
  map::VoxelGrid grid;
  BoxRoom(double resolution)
      : res(resolution),
        grid(Index3(static_cast<int>(std::lround(6.0 / resolution)),
                    static_cast<int>(std::lround(6.0 / resolution)),
                    static_cast<int>(std::lround(1.2 / resolution))),
             resolution, Eigen::Vector3d::Zero(), map::VoxelState::kFree) {
    // x ∈ [2.5, 3.5], y ∈ [2, 4]: voxel-aligned at both resolutions.
    const Index3 size = grid.size();
    for (int z = 0; z < size.z(); ++z)
      for (int y = 0; y < size.y(); ++y)
        for (int x = 0; x < size.x(); ++x) {
          const Eigen::Vector3d c = grid.centre(Index3(x, y, z));
          if (c.x() > 2.5 && c.x() < 3.5 && c.y() > 2.0 && c.y() < 4.0)
            grid.set_state(Index3(x, y, z), map::VoxelState::kOccupied);
        }
  }
};

// The taut result is never below the true optimum L*(r) (each point truly keeps r: the field is a
// lower bound), and at most the optimum for a radius inflated by the field's in-plane
// conservatism: off voxel centres the bound is the minimum over the surrounding lattice square, at
// most √2/2 voxel below the true distance (the path stays in the voxel-centre plane z). Plus 5 mm
// for the chords standing in for the arcs and the minimum gain at which refinement stops.
TEST(Taut, WrapsABoxAtTheHandComputedLength) {
  for (const double res : {0.1, 0.05}) {
    const BoxRoom room(res);
    const map::DistanceField field(room.grid, map::UnknownPolicy::kOccupied);
    const double r = 0.3;
    const double z = room.grid.centre(Index3(0, 0, room.grid.size().z() / 2)).z();
    // Just below the box's mid-height line, so that the wrap below it is the shortest.
    const Eigen::Vector3d s(1.0 + res / 2, 3.0 - res / 2, z);
    const Eigen::Vector3d g(5.0 - res / 2, 3.0 - res / 2, z);
    // A wide detour below the box: clear, and far from taut.
    const Path input{s, {2.0, 1.0, z}, {4.0, 1.0, z}, g};
    ASSERT_EQ(verify(input, s, g, field, r), "");
    TautOptions options;
    options.max_evaluations = 200'000;
    const TautResult taut = tauten(input, field, r, options);
    EXPECT_EQ(verify(taut.path, s, g, field, r), "");
    const double length = polyline_length_of(taut.path);
    // C1 = (2.5, 2.0): offsets from S along x and across (down) y.
    const double along = 2.5 - s.x();
    const double across = s.y() - 2.0;
    const double flat = 1.0;
    const double optimum = wrap_length(along, across, flat, r);
    const double inflated = wrap_length(along, across, flat, r + std::sqrt(0.5) * res);
    EXPECT_GE(length, optimum - 1e-9) << "res " << res;
    EXPECT_LE(length, inflated + 0.005) << "res " << res;
    EXPECT_GT(taut.cuts, 0) << "the rounded corners need more than one vertex each";
    EXPECT_FALSE(taut.budget_exhausted);
    std::printf(
        "box res %.2f: input %.4f taut %.4f optimum %.4f (inflated %.4f), %zu vertices, "
        "%lld evaluations\n",
        res, polyline_length_of(input), length, optimum, inflated, taut.path.size(),
        static_cast<long long>(taut.evaluations));
  }
}

// A wall across a closed room with a 1 × 1 m hole; start and goal 0.55 m above the hole's upper
// face, so the shortest path dips under that face through the hole: the same two-corner wrap
// (the upper face's two edges, 0.2 m apart), with the hole's other faces ≥ 0.45 m away.
TEST(Taut, ThreadsAWallWithAHole) {
  const double res = 0.1;
  map::VoxelGrid grid(Index3(60, 50, 30), res, Eigen::Vector3d::Zero(), map::VoxelState::kFree);
  for (int z = 0; z < 30; ++z)
    for (int y = 0; y < 50; ++y)
      for (int x = 29; x < 31; ++x) {                              // x ∈ [2.9, 3.1]
        const bool hole = y >= 20 && y < 30 && z >= 10 && z < 20;  // y ∈ [2, 3], z ∈ [1, 2]
        if (!hole) grid.set_state(Index3(x, y, z), map::VoxelState::kOccupied);
      }
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  const double r = 0.3;
  const Eigen::Vector3d s(1.05, 3.55, 1.55);
  const Eigen::Vector3d g(4.95, 3.55, 1.55);
  const Path input{s, {2.05, 2.45, 1.55}, {4.05, 2.45, 1.55}, g};
  ASSERT_EQ(verify(input, s, g, field, r), "");
  const TautResult taut = tauten(input, field, r);
  EXPECT_EQ(verify(taut.path, s, g, field, r), "");
  const double length = polyline_length_of(taut.path);
  const double along = 2.9 - s.x();
  const double across = s.y() - 3.0;
  const double optimum = wrap_length(along, across, 0.2, r);
  const double inflated = wrap_length(along, across, 0.2, r + std::sqrt(0.5) * res);
  EXPECT_GE(length, optimum - 1e-9);
  EXPECT_LE(length, inflated + 0.005);
  std::printf("hole: input %.4f taut %.4f optimum %.4f (inflated %.4f), %zu vertices\n",
              polyline_length_of(input), length, optimum, inflated, taut.path.size());
}

// One side of a wrap in a cross-section: from P to the circle of radius r about the convex corner
// C (tangent), then the arc to where the path runs level (w = C.w + r) over the top face.
double side_to_level(Eigen::Vector2d p, Eigen::Vector2d c, double r) {
  const double d = (c - p).norm();
  const double turn = std::atan2(c.y() - p.y(), std::abs(c.x() - p.x())) + std::asin(r / d);
  return std::sqrt(d * d - r * r) + r * turn;
}

// A genuinely 3D reference: a ridge (x ∈ [2.5, 3.5], z ∈ [0, 1.5]) across the whole width of a
// closed room, start and goal on either side at different heights and 1.7 m apart along the
// ridge. The obstacle is a prism along y, so the shortest path at radius r projects onto the xz
// cross-section as the 2D shortest path over the two top edges (tangent, arc, 1 m level run, arc,
// tangent: length L) and, unrolled (planes and cylinders along y are developable), is a straight
// line: L* = √(L² + Δy²). Any other path projects to a path at least L long. The input is the
// A* + shortcut path of the same query; taut must land between L*(r) and L*(r + √3/2 voxel) + 5 mm
// (off the lattice the field's bound is up to half a voxel diagonal below the true clearance).
TEST(Taut, CrossesARidgeAtTheUnrolledShortestLength) {
  const double res = 0.1;
  map::VoxelGrid grid(Index3(60, 30, 30), res, Eigen::Vector3d::Zero(), map::VoxelState::kFree);
  for (int z = 0; z < 15; ++z)
    for (int y = 0; y < 30; ++y)
      for (int x = 25; x < 35; ++x) grid.set_state(Index3(x, y, z), map::VoxelState::kOccupied);
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  const Eigen::Vector3d s(1.05, 0.65, 0.55);
  const Eigen::Vector3d g(4.95, 2.35, 0.95);
  auto planner = plan::make_planner("astar", field);
  for (const double r : {0.0, 0.3}) {
    plan::PlanRequest request;
    request.start = s;
    request.goal = g;
    request.radius_m = r;
    const plan::PlanResult planned = planner->plan(request);
    ASSERT_EQ(planned.status, plan::PlanStatus::kOk) << planned.reason;
    const Path input = shortcut(planned.waypoints, field, r);
    TautOptions options;
    options.max_evaluations = 200'000;
    const TautResult taut = tauten(input, field, r, options);
    EXPECT_EQ(verify(taut.path, s, g, field, r), "");
    const double length = polyline_length_of(taut.path);
    EXPECT_LE(length, polyline_length_of(input));
    const auto optimum_at = [&](double radius) {
      const double level = side_to_level({s.x(), s.z()}, {2.5, 1.5}, radius) + 1.0 +
                           side_to_level({g.x(), g.z()}, {3.5, 1.5}, radius);
      return std::hypot(level, g.y() - s.y());
    };
    const double optimum = optimum_at(r);
    const double inflated = optimum_at(r + std::sqrt(0.75) * res);
    EXPECT_GE(length, optimum - 1e-9) << "r " << r;
    EXPECT_LE(length, inflated + 0.005) << "r " << r;
    const double brute = brute_min_clearance(grid, taut.path);
    if (r > 0.0) {
      EXPECT_GE(brute, r - 1e-9);
    } else {
      EXPECT_GT(brute, 0.0);
    }
    EXPECT_EQ(tauten(input, field, r, options).path, taut.path) << "not deterministic";
    std::printf(
        "ridge r %.1f: A*+shortcut %.4f taut %.4f optimum %.4f (inflated %.4f), %zu "
        "vertices, %lld evaluations\n",
        r, polyline_length_of(input), length, optimum, inflated, taut.path.size(),
        static_cast<long long>(taut.evaluations));
  }
}

// Small random maps, A* + shortcut paths at several radii: tauten never lengthens them, keeps the
// endpoints, is bit-identical on a second run, and every dense sample keeps the radius against a
// brute-force distance to every blocked voxel.
TEST(Taut, NeverLongerNeverBelowTheRadiusOnRandomMaps) {
  int checked = 0;
  int shortened = 0;
  const int maps = test::sanitized() ? 2 : 6;
  for (int seed = 1; seed <= maps; ++seed) {
    const map::VoxelGrid grid =
        test::random_grid(Index3(16, 16, 8), 0.12, 0.03, static_cast<std::uint64_t>(seed), 0.5);
    const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
    auto planner = plan::make_planner("astar", field);
    SplitMix64 rng(static_cast<std::uint64_t>(100 + seed));
    const Eigen::Vector3d lo = grid.bounds_min();
    const Eigen::Vector3d hi = grid.bounds_max();
    for (int q = 0; q < 9; ++q) {
      plan::PlanRequest request;
      request.radius_m = q % 3 == 0 ? 0.0 : (q % 3 == 1 ? 0.3 : 0.55);
      request.budget.time_ms = std::numeric_limits<double>::infinity();
      const auto free_point = [&] {
        Eigen::Vector3d p;
        do {
          p = {rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()),
               rng.uniform(lo.z(), hi.z())};
        } while (field.clearance(p) <= request.radius_m);
        return p;
      };
      request.start = free_point();
      request.goal = free_point();
      const plan::PlanResult planned = planner->plan(request);
      if (planned.status != plan::PlanStatus::kOk) continue;
      const Path input = shortcut(planned.waypoints, field, request.radius_m);
      const TautResult first = tauten(input, field, request.radius_m);
      const TautResult second = tauten(input, field, request.radius_m);
      EXPECT_EQ(first.path, second.path) << "not deterministic";
      EXPECT_EQ(first.evaluations, second.evaluations);
      ASSERT_GE(first.path.size(), 2U);
      EXPECT_EQ(first.path.front(), input.front());
      EXPECT_EQ(first.path.back(), input.back());
      const double before = polyline_length_of(input);
      const double after = polyline_length_of(first.path);
      EXPECT_LE(after, before);
      EXPECT_EQ(verify(first.path, input.front(), input.back(), field, request.radius_m), "");
      const double brute = brute_min_clearance(grid, first.path);
      // Radius 0 means "never touch a blocked cube".
      if (request.radius_m > 0.0) {
        EXPECT_GE(brute, request.radius_m - 1e-9) << "map " << seed << " query " << q;
      } else {
        EXPECT_GT(brute, 0.0) << "map " << seed << " query " << q;
      }
      ++checked;
      if (after < before - 1e-6) ++shortened;
    }
  }
  EXPECT_GT(checked, 3 * maps);  // most random queries are connected
  EXPECT_GT(shortened, checked / 3) << "tautening shortened too few paths";
}

// The budget is honoured and a cut-short run still returns a valid path no longer than its input.
TEST(Taut, StopsAtTheEvaluationBudget) {
  const BoxRoom room(0.1);
  const map::DistanceField field(room.grid, map::UnknownPolicy::kOccupied);
  const double z = 0.55;
  const Eigen::Vector3d s(1.05, 3.05, z), g(4.95, 3.05, z);
  const Path input{s, {2.0, 1.0, z}, {4.0, 1.0, z}, g};
  TautOptions options;
  options.max_evaluations = 25;
  const TautResult r = tauten(input, field, 0.3, options);
  EXPECT_TRUE(r.budget_exhausted);
  EXPECT_LE(r.evaluations, 25);
  EXPECT_EQ(verify(r.path, s, g, field, 0.3), "");
  EXPECT_LE(polyline_length_of(r.path), polyline_length_of(input));
}

TEST(Taut, IsASimplificationChoice) {
  Simplification how{};
  ASSERT_TRUE(parse_simplification("taut", how));
  EXPECT_EQ(how, Simplification::kTaut);
  EXPECT_STREQ(to_string(how), "taut");
}

}  // namespace
}  // namespace mavnav::path
