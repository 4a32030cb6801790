#include "mavnav/plan/harmonic.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numbers>
#include <sstream>

#include "mavnav/core/error.hpp"

namespace mavnav::plan {
namespace {

// Voxels per TBB task of a colour's sweep: large enough that scheduling costs nothing next to
// the updates, small enough for both cores on the small windows.
constexpr std::size_t kHarmonicSweepGrain = 16384;
// The cascade stops coarsening before a level would be thinner than this many voxels in some
// axis, or hold fewer unknowns than the second: below that a coarse guess carries no information.
constexpr int kHarmonicCoarsestVoxels = 2;
constexpr std::size_t kHarmonicCoarsestUnknowns = 64;
// Sweeps on the coarsest level per V-cycle: ∝ its width² (Gauss–Seidel's rate there), capped.
std::int64_t harmonic_coarsest_sweeps(const map::Index3& dims) {
  const std::int64_t width = dims.maxCoeff();
  return std::clamp<std::int64_t>(width * width / 2, 16, 256);
}

std::string harmonic_voxel(const map::Index3& v) {
  std::ostringstream s;
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

double harmonic_elapsed_ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since)
      .count();
}

// One level of the cascade: a padded box of voxels, its unknowns by colour in memory order and ψ.
struct HarmonicLevel {
  map::Index3 dims = map::Index3::Zero();  // unpadded
  std::int64_t stride_y = 0;
  std::int64_t stride_z = 0;
  std::vector<std::uint8_t> kind;  // per padded voxel: 0 fixed at ψ = 0, 1 unknown, 2 the goal
  std::vector<HarmonicPlanner::Potential> psi;  // on a coarse level: the correction e
  std::vector<HarmonicPlanner::Potential> rhs;  // coarse levels: the restricted residual
  std::vector<std::uint32_t> red;
  std::vector<std::uint32_t> black;
  std::int64_t goal = 0;
  [[nodiscard]] std::int64_t index(const map::Index3& v) const {
    return (v.x() + 1) + (v.y() + 1) * stride_y + (v.z() + 1) * stride_z;
  }
  [[nodiscard]] map::Index3 local(std::int64_t i) const {
    const std::int64_t z = i / stride_z;
    const std::int64_t y = (i - z * stride_z) / stride_y;
    const std::int64_t x = i - z * stride_z - y * stride_y;
    return {static_cast<int>(x - 1), static_cast<int>(y - 1), static_cast<int>(z - 1)};
  }
};

// The level twice as coarse as `fine`: a coarse voxel is an unknown only when all 8 of its fine
// voxels are unknowns (or the goal) and it is face-connected to the coarse goal voxel (the one
// holding the fine goal, a Dirichlet voxel). So the coarse free space lies inside the fine one and
// a correction does not leak through a one-voxel wall into a region the fine field does not
// connect there. (Its ψ, 6^−d at coarse depth d, is overwritten: a coarse level holds a
// correction.)
HarmonicLevel harmonic_coarsen(const HarmonicLevel& fine) {
  HarmonicLevel c;
  c.dims = (fine.dims + map::Index3::Ones()) / 2;
  c.stride_y = c.dims.x() + 2;
  c.stride_z = c.stride_y * (c.dims.y() + 2);
  const std::int64_t count = c.stride_z * (c.dims.z() + 2);
  c.kind.assign(static_cast<std::size_t>(count), 0);
  for (int z = 0; z < c.dims.z(); ++z) {
    for (int y = 0; y < c.dims.y(); ++y) {
      for (int x = 0; x < c.dims.x(); ++x) {
        bool all = true;
        for (int k = 0; k < 8 && all; ++k) {
          const map::Index3 f(2 * x + (k & 1), 2 * y + ((k >> 1) & 1), 2 * z + ((k >> 2) & 1));
          all = (f.array() < fine.dims.array()).all() && fine.kind[fine.index(f)] != 0;
        }
        if (all) c.kind[c.index(map::Index3(x, y, z))] = 1;
      }
    }
  }
  const map::Index3 goal = fine.local(fine.goal) / 2;
  c.goal = c.index(goal);
  c.kind[c.goal] = 2;
  c.psi.assign(static_cast<std::size_t>(count), HarmonicPlanner::Potential{0});
  c.psi[c.goal] = 1;
  std::vector<std::int64_t> order{c.goal};
  const std::int64_t step[6] = {1, -1, c.stride_y, -c.stride_y, c.stride_z, -c.stride_z};
  std::vector<std::uint8_t> seen(static_cast<std::size_t>(count), 0);
  seen[c.goal] = 1;
  for (std::size_t next = 0; next < order.size(); ++next) {
    const std::int64_t i = order[next];
    for (const std::int64_t d : step) {
      const std::int64_t j = i + d;
      if (seen[j] != 0 || c.kind[j] != 1) continue;
      seen[j] = 1;
      c.psi[j] = c.psi[i] / 6;
      order.push_back(j);
    }
  }
  for (std::int64_t i = 0; i < count; ++i) {
    if (c.kind[i] == 1 && seen[i] == 0) c.kind[i] = 0;  // not connected to the goal
  }
  order.erase(order.begin());
  std::sort(order.begin(), order.end());
  for (const std::int64_t i : order) {
    const map::Index3 v = c.local(i);
    ((v.x() + v.y() + v.z()) % 2 == 0 ? c.red : c.black).push_back(static_cast<std::uint32_t>(i));
  }
  return c;
}

}  // namespace

HarmonicPlanner::HarmonicPlanner(const map::DistanceField& field, HarmonicSettings settings)
    : grid_search_(field), settings_(settings) {
  const map::Index3 padded = field.grid().size() + map::Index3::Constant(2);
  stride_y_ = padded.x();
  stride_z_ = std::int64_t{padded.x()} * padded.y();
  moves_ = GridMoves(stride_y_, stride_z_);
  if (!(settings_.tolerance > 0.0) || settings_.min_margin_voxels < 1 ||
      !(settings_.margin_fraction >= 0.0) || settings_.cached_solutions < 1 ||
      !(settings_.max_window_mb > 0.0) || settings_.coarse_levels < 0 ||
      !(settings_.relaxation > 0.0 && settings_.relaxation < 2.0)) {
    throw Error(ErrorKind::kBadInput,
                "harmonic: tolerance must be > 0, the margin >= 1 voxel and the fraction >= 0, "
                "at least one solution cached, a positive window memory limit, coarse levels >= 0 "
                "and the relaxation in (0, 2)");
  }
}

const HarmonicPlanner::Solution* HarmonicPlanner::find(const map::Index3& goal,
                                                       double radius_m) const {
  for (const auto& s : cache_) {
    if (s->goal == goal && s->radius_m == radius_m) return s.get();
  }
  return nullptr;
}

double HarmonicPlanner::psi(const map::Index3& goal, double radius_m, const map::Index3& v) const {
  const Solution* s = find(goal, radius_m);
  if (s == nullptr) return -1.0;
  if (!s->contains(v)) return 0.0;
  return static_cast<double>(s->psi[s->index(v)]);
}

double HarmonicPlanner::log10_psi(const map::Index3& goal, double radius_m,
                                  const map::Index3& v) const {
  const Solution* s = find(goal, radius_m);
  if (s == nullptr || !s->contains(v) || !(s->psi[s->index(v)] > 0)) {
    return -std::numeric_limits<double>::infinity();
  }
  return static_cast<double>(std::log10(s->psi[s->index(v)]));
}

const HarmonicPlanner::Solution* HarmonicPlanner::solve(const PlanRequest& request,
                                                        const GridSearch::PreparedQuery& query,
                                                        const map::Index3& start,
                                                        const map::Index3& goal,
                                                        PlanResult& result) {
  const auto solve_started = std::chrono::steady_clock::now();
  const std::uint8_t* const traversable = query.traversability->traversable.data();
  const map::Index3 size = grid_search_.field().grid().size();
  auto solution = std::make_unique<Solution>();
  Solution& s = *solution;
  s.goal = goal;
  s.radius_m = request.radius_m;

  // The window: grown until the goal's flood inside it reaches the start. Outside the window
  // ψ = 0 (φ = 1, as at an obstacle), so what is solved is a harmonic function of the window's
  // free space: still without local minima, only bent by the window's walls where they are near.
  const map::Index3 box_lo = start.cwiseMin(goal);
  const map::Index3 box_hi = start.cwiseMax(goal) + map::Index3::Ones();
  int margin = std::max(
      settings_.min_margin_voxels,
      static_cast<int>(std::ceil(settings_.margin_fraction * (box_hi - box_lo).maxCoeff())));
  std::vector<std::uint8_t> reached;
  std::vector<map::Index3> frontier;
  std::vector<std::int32_t> depth;  // breadth-first face moves from the goal, per frontier entry
  for (;;) {
    s.lo = (box_lo - map::Index3::Constant(margin)).cwiseMax(map::Index3::Zero());
    s.hi = (box_hi + map::Index3::Constant(margin)).cwiseMin(size);
    const map::Index3 padded = s.hi - s.lo + map::Index3::Constant(2);
    s.stride_y = padded.x();
    s.stride_z = std::int64_t{padded.x()} * padded.y();
    const std::int64_t count = s.stride_z * padded.z();
    // ψ, the flood's marks and its queue (the upper bound: every voxel an unknown).
    // The coarse levels (ψ, right-hand side, marks and lists per coarse voxel, 1/8 + 1/64 + … of
    // the voxels) add less than a quarter.
    const double megabytes =
        double(count) * (sizeof(Potential) + 1 + sizeof(map::Index3) + 2 * sizeof(std::int32_t)) /
        double(1 << 20) * (settings_.coarse_levels > 0 ? 1.25 : 1.0);
    if (megabytes > settings_.max_window_mb) {
      std::ostringstream reason;
      reason << "harmonic: the window of " << count << " voxels around start and goal would need "
             << std::lround(megabytes) << " MB, over the limit of " << settings_.max_window_mb
             << " MB";
      grid_search_.fail(query, PlanStatus::kBudgetExhausted, reason.str(), result);
      return nullptr;
    }
    reached.assign(static_cast<std::size_t>(count), 0);
    frontier.clear();
    frontier.push_back(goal);
    depth.assign(1, 0);
    reached[s.index(goal)] = 1;
    bool start_reached = start == goal;
    for (std::size_t next = 0; next < frontier.size(); ++next) {
      const map::Index3 v = frontier[next];
      for (int axis = 0; axis < 3; ++axis) {
        for (const int step : {-1, 1}) {
          map::Index3 w = v;
          w[axis] += step;
          if (!s.contains(w) || reached[s.index(w)] != 0 ||
              traversable[grid_search_.padded_index(w)] == 0) {
            continue;
          }
          reached[s.index(w)] = 1;
          frontier.push_back(w);
          depth.push_back(depth[next] + 1);
          start_reached = start_reached || w == start;
        }
      }
    }
    if (start_reached) break;
    // The flood is not free on a large map: the time budget (which, as for every grid planner,
    // counts the per-radius set-up too) is checked after each one.
    if (harmonic_elapsed_ms(query.started) > request.budget.time_ms) {
      std::ostringstream reason;
      reason << "harmonic: time budget of " << request.budget.time_ms
             << " ms exhausted before the potential converged (while finding the window: a flood "
                "of "
             << frontier.size() << " voxels with a margin of " << margin
             << " voxels did not reach the start)";
      grid_search_.fail(query, PlanStatus::kBudgetExhausted, reason.str(), result);
      return nullptr;
    }
    if (s.lo == map::Index3::Zero() && s.hi == size) {
      // prepare() found start and goal in one component, so the whole grid connects them.
      grid_search_.fail(query, PlanStatus::kNoPath,
                        "harmonic: the start is not connected to the goal (inconsistent "
                        "components)",
                        result);
      return nullptr;
    }
    margin *= 2;
  }
  // The unknowns, split by colour and in memory order, and the first guess ψ = 6^−d at
  // breadth-first depth d: each voxel holds at least a sixth of its parent's ψ, so this is a
  // subsolution (ψ_i ≤ the mean of its neighbours) below the solution.
  const map::Index3 padded = s.hi - s.lo + map::Index3::Constant(2);
  std::vector<HarmonicLevel> levels(1);
  HarmonicLevel& finest = levels[0];
  finest.dims = s.hi - s.lo;
  finest.stride_y = s.stride_y;
  finest.stride_z = s.stride_z;
  finest.psi.assign(static_cast<std::size_t>(s.stride_z * padded.z()), Potential{0});
  {
    std::vector<Potential> six_power{1};
    std::vector<std::int64_t> order;
    order.reserve(frontier.size());
    for (std::size_t k = 0; k < frontier.size(); ++k) {
      const std::int64_t i = s.index(frontier[k]);
      while (six_power.size() <= static_cast<std::size_t>(depth[k])) {
        six_power.push_back(six_power.back() / 6);
      }
      finest.psi[i] = six_power[depth[k]];
      if (k > 0) order.push_back(i);  // frontier[0] is the goal, fixed at ψ = 1
    }
    std::sort(order.begin(), order.end());
    for (const std::int64_t i : order) {
      const map::Index3 v = finest.local(i);
      ((v.x() + v.y() + v.z()) % 2 == 0 ? finest.red : finest.black)
          .push_back(static_cast<std::uint32_t>(i));
    }
  }
  finest.goal = s.index(goal);
  reached[finest.goal] = 2;
  finest.kind = std::move(reached);  // 1 on the flood's voxels: the unknowns
  s.solved_voxels = static_cast<std::int64_t>(frontier.size());
  std::vector<map::Index3>().swap(frontier);
  std::vector<std::int32_t>().swap(depth);
  report_.window_voxels = (s.hi - s.lo).cast<std::int64_t>().prod();
  report_.solved_voxels = s.solved_voxels;
  // The coarse levels of the V-cycles (HarmonicSettings::coarse_levels), each half the last.
  while (static_cast<int>(levels.size()) <= settings_.coarse_levels &&
         levels.back().dims.minCoeff() >= 2 * kHarmonicCoarsestVoxels) {
    HarmonicLevel coarse = harmonic_coarsen(levels.back());
    if (coarse.red.size() + coarse.black.size() < kHarmonicCoarsestUnknowns) break;
    levels.push_back(std::move(coarse));
  }
  for (HarmonicLevel& level : levels) std::vector<std::uint8_t>().swap(level.kind);

  // Gauss–Seidel (ω = 1) from a subsolution only ever raises ψ, and every iterate stays a
  // subsolution: an updated voxel equals the mean of its neighbours, which only rise afterwards.
  // So no value turns negative and nothing cancels: a sum of positive terms keeps its relative
  // precision at 10^−600 as at 1. Over-relaxation (ω > 1) loses that: its overshoot leaves the far,
  // tiny ψ negative until the absolute error falls below them (docs/plan.md has the measurement).
  // A prolonged coarse guess is not a subsolution everywhere, but it is positive, and so are all
  // Gauss–Seidel iterates from it (means of non-negative values, the goal's 1 among them).
  const double omega = settings_.relaxation;
  report_.relaxation = omega;
  const Potential w = static_cast<Potential>(omega);
  const Potential sixth = Potential{1} / 6;
  // One colour's updates; each reads only the other colour, so neither the order of the voxels
  // nor TBB's split changes a value. Returns the largest relative change of ψ (infinite where ψ
  // is not positive: over-relaxation's overshoot, or an underflow).
  const auto relax = [&](HarmonicLevel& level, const std::vector<std::uint32_t>& voxels) {
    Potential* const psi = level.psi.data();
    const std::int64_t sy = level.stride_y;
    const std::int64_t sz = level.stride_z;
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, voxels.size(), kHarmonicSweepGrain), 0.0,
        [&](const tbb::blocked_range<std::size_t>& range, double largest) {
          for (std::size_t k = range.begin(); k != range.end(); ++k) {
            const std::int64_t i = voxels[k];
            const Potential mean = ((psi[i - 1] + psi[i + 1]) + (psi[i - sy] + psi[i + sy]) +
                                    (psi[i - sz] + psi[i + sz])) *
                                   sixth;
            const Potential old = psi[i];
            const Potential now = omega == 1.0 ? mean : old + w * (mean - old);
            psi[i] = now;
            const double change = now > 0 ? static_cast<double>(std::fabs(now - old) / now)
                                          : std::numeric_limits<double>::infinity();
            largest = std::max(largest, change);
          }
          return largest;
        },
        [](double a, double b) { return std::max(a, b); });
  };
  // Coarse-grid correction (HarmonicSettings::coarse_levels): V-cycles of the correction scheme.
  // Level k+1 solves (I − M)e = 4·(the mean of level k's residual over its 8 voxels) — the
  // operator I − M (M: the mean of the six face neighbours) is h²/6 times −Δ, so it is four times
  // larger on the twice as coarse grid — with e = 0 on its boundary, by two red–black sweeps
  // before and after the next coarser level (the coarsest: sweeps ∝ its width²), and its e is
  // interpolated trilinearly back up. A correction only ever lowers a finest ψ to half its value,
  // so ψ stays positive (a linear correction is absolute: it cannot resolve a ψ of 10^−600, which
  // the finest Gauss–Seidel sweeps still converge in relative terms). Each V-cycle starts and ends
  // with one finest sweep, and the solve stops at the first finest sweep whose largest relative
  // change is below the tolerance: the plain solve's criterion. When three cycles in a row do not
  // lower that change, the corrections are dropped and plain sweeps go on.
  for (std::size_t k = 1; k < levels.size(); ++k) {
    std::fill(levels[k].psi.begin(), levels[k].psi.end(), Potential{0});
    levels[k].rhs.assign(levels[k].psi.size(), Potential{0});
  }
  const auto smooth = [&](HarmonicLevel& level) {
    Potential* const e = level.psi.data();
    const Potential* const f = level.rhs.data();
    const std::int64_t sy = level.stride_y;
    const std::int64_t sz = level.stride_z;
    for (const auto* colour : {&level.red, &level.black}) {
      const std::vector<std::uint32_t>& voxels = *colour;
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, voxels.size(), kHarmonicSweepGrain),
          [&](const tbb::blocked_range<std::size_t>& range) {
            for (std::size_t k = range.begin(); k != range.end(); ++k) {
              const std::int64_t i = voxels[k];
              e[i] = ((e[i - 1] + e[i + 1]) + (e[i - sy] + e[i + sy]) + (e[i - sz] + e[i + sz])) *
                         sixth +
                     f[i];
            }
          });
    }
    ++report_.coarse_sweeps;
    report_.updates += static_cast<std::int64_t>(level.red.size() + level.black.size());
  };
  // fine's residual f + M x − x, restricted into coarse's right-hand side.
  const auto restrict_residual = [&](const HarmonicLevel& fine, HarmonicLevel& coarse) {
    const Potential* const x = fine.psi.data();
    const Potential* const f = fine.rhs.empty() ? nullptr : fine.rhs.data();
    const std::int64_t sy = fine.stride_y;
    const std::int64_t sz = fine.stride_z;
    for (const auto* colour : {&coarse.red, &coarse.black}) {
      const std::vector<std::uint32_t>& cells = *colour;
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, cells.size(), kHarmonicSweepGrain / 8),
          [&](const tbb::blocked_range<std::size_t>& range) {
            for (std::size_t k = range.begin(); k != range.end(); ++k) {
              const map::Index3 c = coarse.local(cells[k]);
              Potential sum = 0;
              for (int child = 0; child < 8; ++child) {
                const std::int64_t i =
                    fine.index(map::Index3(2 * c.x() + (child & 1), 2 * c.y() + ((child >> 1) & 1),
                                           2 * c.z() + ((child >> 2) & 1)));
                if (i == fine.goal) continue;  // Dirichlet: no residual
                const Potential mean =
                    ((x[i - 1] + x[i + 1]) + (x[i - sy] + x[i + sy]) + (x[i - sz] + x[i + sz])) *
                    sixth;
                sum += mean - x[i] + (f != nullptr ? f[i] : Potential{0});
              }
              coarse.rhs[cells[k]] = sum / 2;  // 4 × the mean of the 8
            }
          });
    }
  };
  // fine.x += the trilinear interpolation of coarse.e (0 outside coarse's unknowns); on the
  // finest level a value is lowered at most to half.
  const auto add_correction = [&](const HarmonicLevel& coarse, HarmonicLevel& fine,
                                  bool finest_level) {
    const Potential* const e = coarse.psi.data();
    const Potential weight[2] = {Potential{3} / 4, Potential{1} / 4};
    for (const auto* colour : {&fine.red, &fine.black}) {
      const std::vector<std::uint32_t>& voxels = *colour;
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, voxels.size(), kHarmonicSweepGrain),
                        [&](const tbb::blocked_range<std::size_t>& range) {
                          for (std::size_t k = range.begin(); k != range.end(); ++k) {
                            const map::Index3 v = fine.local(voxels[k]);
                            const map::Index3 c = v / 2;
                            const map::Index3 toward(v.x() % 2 == 0 ? -1 : 1,
                                                     v.y() % 2 == 0 ? -1 : 1,
                                                     v.z() % 2 == 0 ? -1 : 1);
                            const std::int64_t base = coarse.index(c);
                            Potential sum = 0;
                            for (int corner = 0; corner < 8; ++corner) {
                              const int a = corner & 1;
                              const int b = (corner >> 1) & 1;
                              const int d = (corner >> 2) & 1;
                              sum += weight[a] * weight[b] * weight[d] *
                                     e[base + a * toward.x() + b * toward.y() * coarse.stride_y +
                                       d * toward.z() * coarse.stride_z];
                            }
                            Potential& x = fine.psi[voxels[k]];
                            x = finest_level ? std::max(x + sum, x / 2) : x + sum;
                          }
                        });
    }
  };
  const auto vcycle = [&](auto&& self, std::size_t at) -> void {
    HarmonicLevel& level = levels[at];
    if (at + 1 == levels.size()) {
      for (std::int64_t k = 0; k < harmonic_coarsest_sweeps(level.dims); ++k) {
        smooth(level);
      }
      return;
    }
    smooth(level);
    smooth(level);
    HarmonicLevel& coarse = levels[at + 1];
    restrict_residual(level, coarse);
    std::fill(coarse.psi.begin(), coarse.psi.end(), Potential{0});
    self(self, at + 1);
    add_correction(coarse, level, false);
    smooth(level);
    smooth(level);
  };
  bool correcting = levels.size() > 1;
  int stalled_cycles = 0;
  double last_cycle_change = std::numeric_limits<double>::infinity();
  HarmonicLevel& top = levels[0];
  const std::int64_t per_sweep = static_cast<std::int64_t>(top.red.size() + top.black.size());
  double last_sweep_ms = 0.0;
  const auto fine_sweep = [&](double& change) {
    const double spent = harmonic_elapsed_ms(query.started);
    std::string exhausted;
    if (report_.updates + per_sweep > request.budget.max_expansions) {
      exhausted =
          "expansion budget of " + std::to_string(request.budget.max_expansions) + " voxel updates";
    } else if (spent + last_sweep_ms > request.budget.time_ms) {
      std::ostringstream t;
      t << "time budget of " << request.budget.time_ms << " ms";
      exhausted = t.str();
    }
    if (!exhausted.empty()) {
      std::ostringstream reason;
      reason << "harmonic: " << exhausted << " exhausted before the potential converged ("
             << report_.sweeps << " sweeps over " << per_sweep << " voxels";
      if (report_.coarse_sweeps > 0) {
        reason << " and " << report_.coarse_sweeps << " coarse-grid sweeps";
      }
      reason << ", largest relative change " << std::setprecision(3) << report_.last_change
             << ", tolerance " << settings_.tolerance << ")";
      report_.solve_ms = harmonic_elapsed_ms(solve_started);
      result.stats.expanded = report_.updates;
      grid_search_.fail(query, PlanStatus::kBudgetExhausted, reason.str(), result);
      return false;
    }
    const auto sweep_started = std::chrono::steady_clock::now();
    change = std::max(relax(top, top.red), relax(top, top.black));
    last_sweep_ms = harmonic_elapsed_ms(sweep_started);
    ++report_.sweeps;
    report_.updates += per_sweep;
    report_.last_change = change;
    return true;
  };
  // The coarse levels' share of a cycle, in updates: bounded before a cycle is started.
  std::int64_t cycle_updates = 0;
  for (std::size_t k = 1; k < levels.size(); ++k) {
    const std::int64_t n = static_cast<std::int64_t>(levels[k].red.size() + levels[k].black.size());
    cycle_updates += n * (k + 1 == levels.size() ? harmonic_coarsest_sweeps(levels[k].dims) : 4);
  }
  for (;;) {
    double change = 0.0;
    if (!fine_sweep(change)) return nullptr;
    if (change < settings_.tolerance) break;
    if (!correcting) continue;
    if (report_.updates + cycle_updates + per_sweep > request.budget.max_expansions ||
        harmonic_elapsed_ms(query.started) + 4 * last_sweep_ms > request.budget.time_ms) {
      correcting = false;  // what budget is left goes to plain sweeps, which fail with the reason
      continue;
    }
    restrict_residual(top, levels[1]);
    std::fill(levels[1].psi.begin(), levels[1].psi.end(), Potential{0});
    vcycle(vcycle, 1);
    add_correction(levels[1], top, true);
    if (!fine_sweep(change)) return nullptr;
    if (change < settings_.tolerance) break;
    stalled_cycles = change < last_cycle_change ? 0 : stalled_cycles + 1;
    last_cycle_change = change;
    if (stalled_cycles >= 3) correcting = false;
  }
  s.psi = std::move(levels[0].psi);
  report_.solve_ms = harmonic_elapsed_ms(solve_started);

  // Replaces an older solution for the same goal, evicts the least recent beyond the limit.
  std::erase_if(cache_, [&](const std::unique_ptr<Solution>& old) {
    return old->goal == goal && old->radius_m == request.radius_m;
  });
  cache_.push_front(std::move(solution));
  while (cache_.size() > static_cast<std::size_t>(settings_.cached_solutions)) cache_.pop_back();
  return cache_.front().get();
}

PlanResult HarmonicPlanner::plan(const PlanRequest& request) {
  PlanResult result;
  report_ = SolveReport{};
  const std::optional<GridSearch::PreparedQuery> prepared = grid_search_.prepare(request, result);
  if (!prepared) return result;
  const GridSearch::PreparedQuery& query = *prepared;
  if (cache_generation_ != grid_search_.field().generation()) {
    cache_.clear();  // solved on a map that has been updated since
    cache_generation_ = grid_search_.field().generation();
  }
  const map::Index3 start = grid_search_.unpadded(query.start_node);
  const map::Index3 goal = grid_search_.unpadded(query.goal_node);
  const Solution* s = find(goal, request.radius_m);
  if (s != nullptr && s->contains(start) && s->psi[s->index(start)] > 0) {
    report_.cached = true;
    report_.solved_voxels = s->solved_voxels;
    report_.window_voxels = (s->hi - s->lo).cast<std::int64_t>().prod();
    // Most recently used first.
    const auto at = std::find_if(cache_.begin(), cache_.end(),
                                 [&](const auto& entry) { return entry.get() == s; });
    std::rotate(cache_.begin(), at, at + 1);
  } else {
    s = solve(request, query, start, goal, result);
    if (s == nullptr) return result;
  }
  result.stats.expanded = report_.updates;

  // Steepest ascent of ψ over the legal grid moves. At the converged discrete solution every
  // unknown's ψ is the mean of its six face neighbours (0 where blocked), so unless all six equal
  // it one is strictly higher, and a face move into a traversable voxel is always legal: the walk
  // rises strictly at every step, cannot cycle, and ends only at the goal (ψ's unique maximum).
  // The strict-rise test below enforces that on the computed values instead of assuming it.
  const std::uint8_t* const traversable = query.traversability->traversable.data();
  std::vector<std::int64_t> nodes{query.start_node};
  map::Index3 v = start;
  std::int64_t node = query.start_node;
  int last_move = -1;
  while (v != goal) {
    if (report_.descent_steps > s->solved_voxels) {
      grid_search_.fail(query, PlanStatus::kNoPath,
                        "harmonic: the descent did not reach the goal within the solved voxels",
                        result);
      return result;
    }
    const Potential here = s->psi[s->index(v)];
    int best = -1;
    Potential best_slope = 0;
    for (std::uint32_t rest = legal_moves(traversable, node, stride_y_, stride_z_); rest != 0;
         rest &= rest - 1) {
      const int m = std::countr_zero(rest);
      const map::Index3 to = v + moves_.dir[m];
      if (!s->contains(to)) continue;
      const Potential there = s->psi[s->index(to)];
      if (!(there > here)) continue;
      // Relative rise per metre: the steepest ascent of ln ψ, whose scale is the same at 10^−600.
      const Potential slope = (there / here - 1) / static_cast<Potential>(moves_.cost[m]);
      if (best < 0 || slope > best_slope) {
        best = m;
        best_slope = slope;
      }
    }
    if (best < 0) {
      std::ostringstream reason;
      reason << "harmonic: the descent stalled at voxel " << harmonic_voxel(v) << " (log10 psi "
             << std::setprecision(6) << static_cast<double>(std::log10(here))
             << ": no neighbour has a higher potential)";
      grid_search_.fail(query, PlanStatus::kNoPath, reason.str(), result);
      return result;
    }
    v += moves_.dir[best];
    node += moves_.offset[best];
    ++report_.descent_steps;
    // A run of one move is one segment: only the voxels where the direction changes are kept.
    if (best == last_move) {
      nodes.back() = node;
    } else {
      nodes.push_back(node);
    }
    last_move = best;
  }
  grid_search_.complete(request, query, nodes, result);
  for (std::size_t i = 1; i < result.waypoints.size(); ++i) {
    if (!grid_search_.field().segment_clear(result.waypoints[i - 1], result.waypoints[i],
                                            request.radius_m)) {
      grid_search_.fail(query, PlanStatus::kNoPath,
                        "harmonic: a segment of the descent failed the swept-sphere test", result);
      return result;
    }
  }
  if (settings_.streamline) {
    std::vector<Eigen::Vector3d> curve;
    // Half-voxel steps: a grid move is at most √3 voxels, so 4 steps per move and some slack.
    if (streamline(*s, request, 4 * report_.descent_steps + 64, curve)) {
      result.waypoints = std::move(curve);
      result.length_m = path_length(result.waypoints);
      result.min_clearance_m =
          proven_min_clearance(grid_search_.field(), result.waypoints, request.radius_m);
      report_.streamline = true;
    }
  }
  result.stats.plan_ms = harmonic_elapsed_ms(query.started);
  return result;
}

bool HarmonicPlanner::sample(const Solution& s, const Eigen::Vector3d& p, Potential& value,
                             Eigen::Vector3d& direction) const {
  const map::VoxelGrid& grid = grid_search_.field().grid();
  const Eigen::Vector3d c = grid.to_centre_coordinates(p);
  const map::Index3 lo(static_cast<int>(std::floor(c.x())), static_cast<int>(std::floor(c.y())),
                       static_cast<int>(std::floor(c.z())));
  const Eigen::Vector3d f = c - lo.cast<double>();
  Potential v[2][2][2];
  for (int dz = 0; dz < 2; ++dz) {
    for (int dy = 0; dy < 2; ++dy) {
      for (int dx = 0; dx < 2; ++dx) {
        const map::Index3 w = lo + map::Index3(dx, dy, dz);
        v[dz][dy][dx] = s.contains(w) ? s.psi[s.index(w)] : Potential{0};
      }
    }
  }
  const Potential fx = f.x();
  const Potential fy = f.y();
  const Potential fz = f.z();
  const auto lerp = [](Potential a, Potential b, Potential t) { return a + (b - a) * t; };
  Potential along_x[2][2];
  Potential gx = 0;
  for (int dz = 0; dz < 2; ++dz) {
    for (int dy = 0; dy < 2; ++dy) {
      along_x[dz][dy] = lerp(v[dz][dy][0], v[dz][dy][1], fx);
      const Potential wy = dy == 1 ? fy : 1 - fy;
      const Potential wz = dz == 1 ? fz : 1 - fz;
      gx += (v[dz][dy][1] - v[dz][dy][0]) * wy * wz;
    }
  }
  const Potential low_z = lerp(along_x[0][0], along_x[0][1], fy);
  const Potential high_z = lerp(along_x[1][0], along_x[1][1], fy);
  value = lerp(low_z, high_z, fz);
  const Potential gy = lerp(along_x[0][1] - along_x[0][0], along_x[1][1] - along_x[1][0], fz);
  const Potential gz = high_z - low_z;
  const Potential norm = std::sqrt(gx * gx + gy * gy + gz * gz);
  if (!(norm > 0)) return false;
  direction = Eigen::Vector3d(static_cast<double>(gx / norm), static_cast<double>(gy / norm),
                              static_cast<double>(gz / norm));
  return true;
}

std::optional<Eigen::Vector3d> HarmonicPlanner::ascent_direction(const Eigen::Vector3d& goal,
                                                                 double radius_m,
                                                                 const Eigen::Vector3d& p) const {
  const map::VoxelGrid& grid = grid_search_.field().grid();
  const map::Index3 goal_voxel = grid.index_of(goal);
  if (!grid.contains(goal_voxel)) return std::nullopt;
  const Solution* s = find(goal_voxel, radius_m);
  if (s == nullptr) return std::nullopt;
  Potential value = 0;
  Eigen::Vector3d direction;
  if (!sample(*s, p, value, direction)) return std::nullopt;
  return direction;
}

bool HarmonicPlanner::streamline(const Solution& s, const PlanRequest& request,
                                 std::int64_t max_steps, std::vector<Eigen::Vector3d>& out) {
  const map::DistanceField& field = grid_search_.field();
  const map::VoxelGrid& grid = field.grid();
  const double res = grid.resolution();
  const double r = request.radius_m;
  const double h = 0.5 * res;
  const Eigen::Vector3d goal = request.goal;
  std::vector<Eigen::Vector3d> dense{request.start};
  Eigen::Vector3d p = request.start;
  Potential value = 0;
  Eigen::Vector3d k1;
  if (!sample(s, p, value, k1)) {
    report_.streamline_stop = "flat gradient at the start";
    return false;
  }
  for (;;) {
    if ((p - goal).norm() <= 1.5 * res && field.segment_clear(p, goal, r)) {
      if ((p - goal).norm() > 0.0) dense.push_back(goal);
      break;
    }
    if (report_.streamline_steps >= max_steps) {
      report_.streamline_stop = "step limit";
      return false;
    }
    Eigen::Vector3d k2;
    Eigen::Vector3d k3;
    Eigen::Vector3d k4;
    Potential unused = 0;
    if (!sample(s, p, value, k1) || !sample(s, p + 0.5 * h * k1, unused, k2) ||
        !sample(s, p + 0.5 * h * k2, unused, k3) || !sample(s, p + h * k3, unused, k4)) {
      report_.streamline_stop = "flat gradient";
      return false;
    }
    const Eigen::Vector3d next = p + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    Potential next_value = 0;
    Eigen::Vector3d unused_direction;
    sample(s, next, next_value, unused_direction);
    if (!(next_value > value)) {
      report_.streamline_stop = "no rise";
      return false;
    }
    if (!field.segment_clear(p, next, r)) {
      report_.streamline_stop = "a step failed the swept-sphere test";
      return false;
    }
    dense.push_back(next);
    p = next;
    ++report_.streamline_steps;
  }
  // Thinning: a point is dropped while every dropped point since the last kept one stays within
  // a tenth of a voxel of the chord from that kept point to the next point, and the chord is clear.
  // The kept point always reaches the current one by a proven segment (a step or a chord).
  out.clear();
  out.push_back(dense.front());
  std::vector<Eigen::Vector3d> dropped;
  const double tolerance = 0.1 * res;
  for (std::size_t k = 1; k + 1 < dense.size(); ++k) {
    dropped.push_back(dense[k]);
    const Eigen::Vector3d a = out.back();
    const Eigen::Vector3d b = dense[k + 1];
    const Eigen::Vector3d ab = b - a;
    const double ab2 = ab.squaredNorm();
    bool close = true;
    for (const Eigen::Vector3d& q : dropped) {
      const double t = ab2 > 0.0 ? std::clamp((q - a).dot(ab) / ab2, 0.0, 1.0) : 0.0;
      if ((a + t * ab - q).norm() > tolerance) {
        close = false;
        break;
      }
    }
    if (!close || !field.segment_clear(a, b, r)) {
      out.push_back(dense[k]);
      dropped.clear();
    }
  }
  out.push_back(dense.back());
  out.front() = request.start;
  out.back() = goal;
  for (std::size_t i = 1; i < out.size(); ++i) {
    if (!field.segment_clear(out[i - 1], out[i], r)) {
      report_.streamline_stop = "a thinned segment failed the swept-sphere test";
      return false;
    }
  }
  return true;
}

}  // namespace mavnav::plan
