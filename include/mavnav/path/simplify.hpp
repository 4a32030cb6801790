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

enum class Simplification { kNone, kCollinear, kShortcut };
// "none" | "collinear" | "shortcut"; false for anything else.
bool parse_simplification(const std::string& text, Simplification& out);
const char* to_string(Simplification s);

// Drops interior nodes that lie on the straight line through their neighbours (within
// `tolerance_m`). The polyline itself does not change beyond that tolerance.
Path remove_collinear(const Path& path, double tolerance_m = 1e-9);

// Greedy forward shortcutting, then the same backward: from each kept node, jump to the farthest
// later node whose straight segment passes field.segment_clear(·, ·, radius). Never longer than the
// input (triangle inequality) and every new segment is proven clear; first and last points kept.
Path shortcut(const Path& path, const map::DistanceField& field, double radius_m);

Path simplify(const Path& path, Simplification how, const map::DistanceField& field,
              double radius_m);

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
std::string verify(const Path& path, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                   const map::DistanceField& field, double radius_m);

}  // namespace mavnav::path
