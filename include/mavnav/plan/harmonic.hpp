// Harmonic potential fields (Connolly, Burns & Weiss 1990), the `harmonic` planner.
//
// The potential φ solves the discrete Laplace equation (every free voxel holds the mean of its six
// face neighbours) with Dirichlet conditions: φ = 1 on voxels not traversable at the query's
// radius (the grid planners' traversability: centre clearance ≥ r) and outside the solved window,
// φ = 0 at the goal voxel. Such a φ has no local minimum away from the boundary (the discrete
// maximum principle), so descending it from any voxel connected to the goal reaches the goal.
//
// The numerical flatness: ψ = 1 − φ (the probability that a random walk from a voxel hits the goal
// before an obstacle) falls by up to 3 − √8 ≈ 0.17 per voxel along a one-voxel corridor, below the
// smallest double after ≈ 400 voxels, where φ turns exactly flat at 1. The planner solves for ψ
// by Gauss–Seidel (ω = 1) in 80-bit extended precision (long double: 15-bit exponent, down to
// 10^−4951, ≈ 6,400 voxels of the steepest decay) from the subsolution ψ = 6^−d at breadth-first
// depth d. Every Gauss–Seidel iterate from a subsolution is again one, so ψ never turns negative
// and nothing cancels: a sum of positive terms keeps its relative precision at 10^−600 as at 1.
// A log-space solve (u = ln ψ, log-sum-exp updates) and linear SOR were tried and measured
// (docs/plan.md): the first costs ≈ 3× per update and diverges when over-relaxed, the second
// leaves far, tiny ψ negative for thousands of sweeps. Limits: a start deeper than the exponent's
// range has ψ = 0 and is reported as no_path; Gauss–Seidel needs ~L² sweeps on a window L voxels
// wide, hence the window, and multigrid V-cycles between its sweeps (coarse_levels) cut them
// ≈ 10× — corrections are linear (absolute) and may lower a ψ at most to half, so the tiny far
// values are still converged, in relative terms, by the finest sweeps.
//
// Solve: red–black Gauss–Seidel over the window's voxels connected to the goal (a flood inside the
// window, which the window grows until it contains the start); TBB over each colour's list (a
// colour reads only the other colour, so the result does not depend on the thread count), until
// the largest relative change of ψ in a sweep is below the tolerance. Budgets: max_expansions
// counts voxel updates (sweeps × solved voxels), time_ms the wall time of the query (the per-radius
// set-up included, as for every grid planner; checked after each flood and before each sweep); a
// solve that does not converge within either returns budget_exhausted saying how far it got.
// Descent: steepest ascent of ln ψ over the 26 legal grid moves (the strict rule of the grid
// planners, so each move keeps clearance ≥ r), strictly rising at every step — a stall is reported
// as no_path with the voxel, never handed to another planner; collinear moves are merged and every
// segment is checked with segment_clear. Then the streamline of ψ's trilinear gradient (RK4) from
// the exact start, every step proven with segment_clear and rising in ψ, thinned where its points
// stay within a tenth of a voxel of a clear chord; when it stalls the grid ascent is the answer.
// The solution is cached per (goal voxel, radius): a new start inside a cached window costs only
// the descent (stats.expanded = 0).
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mavnav/plan/grid_search.hpp"

namespace mavnav::plan {

struct HarmonicSettings {
  // Convergence: the largest |Δψ| / ψ of one sweep (both colours) over the solved voxels.
  // Gauss–Seidel's iterates are subsolutions, so the descent is sound before convergence too; the
  // tolerance decides how harmonic (how far from walls) the field, hence the path, is.
  double tolerance = 1e-5;
  // The window is the box of start and goal widened on each side by max(min_margin_voxels,
  // margin_fraction × the box's largest extent); doubled margin while the start is not connected
  // to the goal inside it, up to the whole grid.
  // Gauss–Seidel needs ~L² sweeps on a window L voxels wide, so the window stays tight.
  int min_margin_voxels = 8;
  double margin_fraction = 0.25;
  // ω in (0, 2): 1 is Gauss–Seidel, whose iterates stay subsolutions (see harmonic.cpp); other
  // values only for experiments.
  double relaxation = 1.0;
  // Memory a solve may take (ψ, the flood and its lists); a larger window is budget_exhausted.
  double max_window_mb = 2048.0;
  // Coarse levels of the multigrid V-cycles (0: plain red–black Gauss–Seidel). Level k halves
  // level k−1 (a coarse voxel is free only when all 8 of its voxels are unknowns); between two
  // finest sweeps, a V-cycle solves the residual's error equation on them and adds the trilinearly
  // interpolated correction (lowering a ψ at most to half, so it stays positive). Same unknowns,
  // boundary and convergence test (a finest sweep's largest relative change) as the plain solve;
  // coarse updates count toward max_expansions (harmonic.cpp, docs/plan.md).
  int coarse_levels = 6;
  // Solutions kept (one per goal voxel and radius, most recent first).
  int cached_solutions = 4;
  // Follow the streamline of the trilinear gradient of ψ (RK4 steps of half a voxel) instead of
  // returning the grid ascent; the grid ascent, found first, is kept when the streamline stalls.
  bool streamline = true;
};

class HarmonicPlanner : public Planner {
 public:
  // 80-bit extended precision on x86-64 (15-bit exponent: down to 1e-4951).
  using Potential = long double;

  // `field` must outlive the planner.
  explicit HarmonicPlanner(const map::DistanceField& field, HarmonicSettings settings = {});
  [[nodiscard]] std::string name() const override { return "harmonic"; }
  PlanResult plan(const PlanRequest& request) override;

  // What the last query's solve did (for tests and benchmarks).
  struct SolveReport {
    bool cached = false;             // the descent reused a cached solution
    std::int64_t sweeps = 0;         // red–black sweeps of the finest level (0 when cached)
    std::int64_t coarse_sweeps = 0;  // red–black sweeps of the cascade's coarser levels
    std::int64_t updates = 0;        // voxel updates of this query, all levels (= stats.expanded)
    std::int64_t solved_voxels = 0;  // voxels of the solution's unknowns
    std::int64_t window_voxels = 0;  // voxels of its window
    double relaxation = 0.0;         // SOR ω
    double last_change = 0.0;        // largest relative change of the last sweep
    double solve_ms = 0.0;
    std::int64_t descent_steps = 0;  // grid moves of the descent
    bool streamline = false;         // the path is the streamline (else the grid ascent)
    std::int64_t streamline_steps = 0;
    std::string streamline_stop;  // why the streamline was not used (empty when it was)
  };
  [[nodiscard]] const SolveReport& last_report() const { return report_; }

  // ψ = 1 − φ at voxel v in the cached solution for (goal voxel, radius), 0 outside its window or
  // where not solved, −1 when no solution for that goal is cached (tests), and its log10
  // (−inf where ψ = 0), which a double holds even where ψ itself would underflow.
  [[nodiscard]] double psi(const map::Index3& goal, double radius_m, const map::Index3& v) const;
  [[nodiscard]] double log10_psi(const map::Index3& goal, double radius_m,
                                 const map::Index3& v) const;
  // The unit ascent direction of ψ at world point p (toward the goal, away from walls: the
  // streamline's direction, from the trilinear interpolation of ψ) in the cached solution for
  // (the voxel of `goal`, radius); nullopt when none is cached, p is outside its window or the
  // gradient vanishes there. A solution is cached by any plan() whose solve converged, also when
  // its descent failed. For the harmonic safeguard (pipeline/harmonic_guidance.hpp).
  [[nodiscard]] std::optional<Eigen::Vector3d> ascent_direction(const Eigen::Vector3d& goal,
                                                                double radius_m,
                                                                const Eigen::Vector3d& p) const;

 private:
  struct Solution {
    map::Index3 goal = map::Index3::Zero();
    double radius_m = 0.0;
    map::Index3 lo = map::Index3::Zero();  // window [lo, hi) in grid voxels
    map::Index3 hi = map::Index3::Zero();
    std::int64_t stride_y = 0;  // of the window padded by one layer
    std::int64_t stride_z = 0;
    std::vector<Potential> psi;  // per padded window voxel, 0 outside the solved set
    std::int64_t solved_voxels = 0;
    [[nodiscard]] bool contains(const map::Index3& v) const {
      return (v.array() >= lo.array()).all() && (v.array() < hi.array()).all();
    }
    [[nodiscard]] std::int64_t index(const map::Index3& v) const {
      return (v.x() - lo.x() + 1) + (v.y() - lo.y() + 1) * stride_y +
             (v.z() - lo.z() + 1) * stride_z;
    }
  };
  [[nodiscard]] const Solution* find(const map::Index3& goal, double radius_m) const;
  // Solves for the query's goal on a window that contains `start`; nullptr after filling
  // `result` when the budget ran out.
  const Solution* solve(const PlanRequest& request, const GridSearch::PreparedQuery& query,
                        const map::Index3& start, const map::Index3& goal, PlanResult& result);

  // ψ trilinearly interpolated between voxel centres at p (0 outside the solved set) and the unit
  // vector of its gradient; false where the gradient vanishes.
  bool sample(const Solution& s, const Eigen::Vector3d& p, Potential& value,
              Eigen::Vector3d& direction) const;
  // The streamline from the request's start to its goal through `s`, thinned (see harmonic.cpp);
  // false, with report_.streamline_stop saying why, when it stalls.
  bool streamline(const Solution& s, const PlanRequest& request, std::int64_t max_steps,
                  std::vector<Eigen::Vector3d>& out);

  GridSearch grid_search_;
  HarmonicSettings settings_;
  std::int64_t stride_y_ = 0;  // of GridSearch's padded grid
  std::int64_t stride_z_ = 0;
  GridMoves moves_;
  std::deque<std::unique_ptr<Solution>> cache_;
  std::uint64_t cache_generation_ = 0;  // the field's generation the cached solutions are for
  SolveReport report_;
};

}  // namespace mavnav::plan
