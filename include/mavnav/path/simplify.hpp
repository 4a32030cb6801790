// Path post-processing, usable after any planner: fewer waypoints, shorter, still safe.
//
// Grid paths zig-zag and stop at every voxel. Collinear-node removal (the seed report's §3.2.4)
// keeps the exact polyline with fewer nodes; shortcutting replaces runs of waypoints by one
// straight segment wherever the swept sphere of radius r is clear on the distance field (never a
// 1-voxel ray march, which clips corners). The verifier is the independent check every output must
// pass.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mavnav/map/distance_field.hpp"

namespace mavnav::path {

using Path = std::vector<Eigen::Vector3d>;

// Σ |p[i+1] − p[i]| (m); 0 for fewer than two points.
double length(const Path& path);

enum class Simplification { kNone, kCollinear, kShortcut, kTaut };
// "none" | "collinear" | "shortcut" | "taut"; false for anything else.
bool parse_simplification(const std::string& text, Simplification& out);
const char* to_string(Simplification s);

// Drops interior nodes that lie on the straight line through their neighbours (within
// `tolerance_m`). The polyline itself does not change beyond that tolerance.
Path remove_collinear(const Path& path, double tolerance_m = 1e-9);

// Greedy forward shortcutting, then the same backward: from each kept node, jump to the farthest
// later node whose straight segment passes field.segment_clear(·, ·, radius). Never longer than the
// input (triangle inequality) and every new segment is proven clear; first and last points kept.
Path shortcut(const Path& path, const map::DistanceField& field, double radius_m);

// kTaut: shortcut, then tauten (path/taut.hpp) with its default budget.
Path simplify(const Path& path, Simplification how, const map::DistanceField& field,
              double radius_m);

// "Push away": shortcut paths wrap tightly around corners and graze walls at exactly r. This moves
// interior waypoints along the distance field's gradient, a step at a time, while that raises the
// proven clearance of their two segments toward `preferred_clearance_m`, keeps both segments clear
// at `radius_m`, and keeps the whole path within (1 + max_lengthening) × its input length. A move
// is taken only when it raises the sum of its two segments' clearances (each capped at the
// preferred value) without lowering the smaller one, so the path's minimum clearance never drops;
// start and goal never move.
struct PushAwayOptions {
  double preferred_clearance_m = 0.0;  // r_pref > radius; nothing moves otherwise
  double max_lengthening = 0.05;       // allowed length increase, as a fraction of the input's
  double step_m = 0.0;                 // move per try; 0: half a voxel
  int max_attempts = 4096;             // tried waypoint moves (the budget)
};
struct PushAwayResult {
  Path path;
  int moves = 0;  // accepted waypoint moves
};
PushAwayResult push_away(const Path& path, const map::DistanceField& field, double radius_m,
                         const PushAwayOptions& options);

struct PathMetrics {
  double length_m = 0.0;
  double min_clearance_m = 0.0;   // lower bound over every point of every segment
  double mean_clearance_m = 0.0;  // over samples every res/2 along the path
  int waypoints = 0;
  double total_turn_rad = 0.0;  // sum of the angles between consecutive segments
};
PathMetrics measure(const Path& path, const map::DistanceField& field);

// The verifier: empty when the path starts at `start`, ends at `goal` and every point of every
// segment keeps clearance ≥ radius (DistanceField::segment_clear, a conservative exact bound);
// otherwise a sentence saying what is wrong.
// With snap_distance_m > 0 (a query answered with PlanRequest::snap_distance_m), the first and the
// last segment may be snap legs that come closer than the radius, each at most
// snap_distance_m long and touching no blocked cube (unless the endpoint lies in one); every other
// segment keeps the radius.
std::string verify(const Path& path, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                   const map::DistanceField& field, double radius_m, double snap_distance_m = 0.0);

}  // namespace mavnav::path
