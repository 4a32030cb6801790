// Taut paths: off-lattice refinement that pulls a clear path tight around the obstacles'
// clearance surface.
//
// Grid and any-angle planners turn at voxel centres, so even a fully shortcut path is a few
// percent longer than the shortest path at radius r: its corners sit where the lattice put them,
// not where the inflated obstacle's surface is. `tauten` moves interior vertices continuously,
// cuts corners (adding vertices, so that a path wrapping a rounded, inflated edge becomes a fan of
// short chords) and drops vertices that become redundant — every change strictly shortens the
// path and every new segment is proven with DistanceField::segment_clear (the swept-sphere test).
// It converges to a locally taut path: no vertex can be removed, moved toward the line of its
// neighbours or have its corner cut by more than the minimum gain. Deterministic and budgeted by a
// count of swept-sphere tests (never by wall time).
#pragma once

#include <cstdint>

#include "mavnav/map/distance_field.hpp"
#include "mavnav/path/simplify.hpp"

namespace mavnav::path {

struct TautOptions {
  // Sweeps over the path.
  int max_passes = 64;
  // Segment tests (the budget). A test is segment_clear at radius + margin, then at the radius.
  std::int64_t max_evaluations = 20'000;
  // Bisection steps per move, after the full step fails.
  int line_search_steps = 7;
  // Smallest shortening worth a change; 0: default_min_gain(field).
  double min_gain_m = 0.0;
  // Cap on the vertex count (corner cuts add vertices); 0: 4 × input + 64.
  int max_vertices = 0;
  // The conservative swept-sphere bounds depend on where the walk enters each lattice box, so a
  // test at a larger radius does not imply one at a smaller one: every segment is proven at the
  // radius itself (what verify() repeats) and at radius + margin, which keeps the minimum
  // clearance measure() reports (a bisection to 1e-4 m) at or above the radius.
  double clearance_margin_m = 2e-4;
};

struct TautResult {
  Path path;
  int passes = 0;
  std::int64_t evaluations = 0;   // segment tests made
  int moves = 0;                  // vertices moved (toward their neighbours' line, or slid)
  int slides = 0;                 // of which moved along the obstacle's surface
  int cuts = 0;                   // corners cut (one vertex replaced by two)
  int removed = 0;                // vertices dropped because their neighbours see each other
  bool budget_exhausted = false;  // stopped by max_evaluations (the path is still valid)
};

// The minimum gain when TautOptions::min_gain_m is 0: max(1 mm, 1 % of a voxel).
double default_min_gain(const map::DistanceField& field);

// Shortens `path` (start and goal fixed) while every segment it changes passes
// field.segment_clear(·, ·, radius_m). Never longer than its input: each accepted change shortens
// it by at least the minimum gain. Segments of the input that are not clear stay as they are
// (they are never made worse and never used to prove anything).
TautResult tauten(const Path& path, const map::DistanceField& field, double radius_m,
                  const TautOptions& options = {});

}  // namespace mavnav::path
