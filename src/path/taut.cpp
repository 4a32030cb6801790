#include "mavnav/path/taut.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace mavnav::path {

double default_min_gain(const map::DistanceField& field) {
  return std::max(1e-3, 0.01 * field.grid().resolution());
}

namespace {

// The closest point to p on segment a–b.
Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 == 0.0) return a;
  const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return a + t * ab;
}

class Tautener {
 public:
  Tautener(const map::DistanceField& field, double radius_m, const TautOptions& options)
      : field_(field),
        radius_(radius_m),
        margin_radius_(radius_m + std::max(0.0, options.clearance_margin_m)),
        options_(options),
        min_gain_(options.min_gain_m > 0.0 ? options.min_gain_m : default_min_gain(field)) {}

  TautResult run(const Path& input) {
    TautResult result;
    result.path = input;
    if (input.size() <= 2) return result;
    Path& p = result.path;
    const int vertex_cap =
        options_.max_vertices > 0 ? options_.max_vertices : 4 * static_cast<int>(input.size()) + 64;
    // dirty[i]: vertex i or one of its segments changed since it was last tried.
    std::vector<char> dirty(p.size(), 1);
    const auto mark = [&](std::size_t i) {
      if (i > 0 && i + 1 < p.size()) dirty[i] = 1;
    };
    for (int pass = 0; pass < options_.max_passes && !exhausted_; ++pass) {
      ++result.passes;
      bool changed = false;
      std::size_t i = 1;
      while (i + 1 < p.size() && !exhausted_) {
        if (!dirty[i]) {
          ++i;
          continue;
        }
        dirty[i] = 0;
        const Eigen::Vector3d a = p[i - 1];
        const Eigen::Vector3d v = p[i];
        const Eigen::Vector3d c = p[i + 1];
        const double before = (v - a).norm() + (c - v).norm();
        // 1. Redundant: the neighbours see each other (triangle inequality: always shorter).
        if (clear(a, c)) {
          p.erase(p.begin() + static_cast<std::ptrdiff_t>(i));
          dirty.erase(dirty.begin() + static_cast<std::ptrdiff_t>(i));
          mark(i - 1);
          mark(i);
          ++result.removed;
          changed = true;
          continue;  // p[i] is now the old c, marked dirty
        }
        // 2. Move toward the neighbours' line (string pulling), as far as both segments stay
        // clear.
        const Eigen::Vector3d foot = closest_on_segment(v, a, c);
        const Eigen::Vector3d step = foot - v;
        const double t = line_search([&](double s) {
          const Eigen::Vector3d q = v + s * step;
          return clear(a, q) && clear(q, c);
        });
        if (t > 0.0) {
          const Eigen::Vector3d q = v + t * step;
          const double after = (q - a).norm() + (c - q).norm();
          if (before - after >= min_gain_) {
            p[i] = q;
            mark(i - 1);
            mark(i);
            mark(i + 1);
            ++result.moves;
            changed = true;
            ++i;
            continue;
          }
        }
        // 3. Slide: the steepest descent of |v − a| + |c − v| without its component into the
        // obstacle (the field's gradient at v), so that a vertex held on an inflated edge moves
        // along it — in 3D the shortest path crosses an edge at a point the lattice rarely
        // offers, and pulling toward a–c only presses the vertex onto the edge.
        if (const Eigen::Vector3d moved = slide(a, v, c); moved != v) {
          const double after = (moved - a).norm() + (c - moved).norm();
          if (before - after >= min_gain_) {
            p[i] = moved;
            mark(i - 1);
            mark(i);
            mark(i + 1);
            ++result.moves;
            ++result.slides;
            changed = true;
            ++i;
            continue;
          }
        }
        // 4. Cut the corner: replace v by a point on each of its segments, at the same distance d
        // from v (a corner around an inflated edge is symmetric), as far as the chord is clear.
        if (static_cast<int>(p.size()) < vertex_cap) {
          const double la = (a - v).norm();
          const double lc = (c - v).norm();
          const double d_max = std::min(la, lc);
          if (d_max > 0.0) {
            const Eigen::Vector3d ua = (a - v) / la;
            const Eigen::Vector3d uc = (c - v) / lc;
            // Gain of a cut at distance d: 2d − |d·ua − d·uc| = d (2 − |ua − uc|).
            const double gain_per_m = 2.0 - (ua - uc).norm();
            if (gain_per_m * d_max >= min_gain_) {
              const auto ends = [&](double s) {
                const double d = s * d_max;
                return std::pair<Eigen::Vector3d, Eigen::Vector3d>(
                    s >= 1.0 && la <= d_max ? a : Eigen::Vector3d(v + d * ua),
                    s >= 1.0 && lc <= d_max ? c : Eigen::Vector3d(v + d * uc));
              };
              const double s = line_search([&](double s_try) {
                const auto [q1, q2] = ends(s_try);
                return clear(q1, q2) && clear(a, q1) && clear(q2, c);
              });
              if (s > 0.0 && gain_per_m * s * d_max >= min_gain_) {
                const auto [q1, q2] = ends(s);
                // An end that landed on a neighbour adds nothing: that is a slide, not a cut.
                const bool keep1 = q1 != a;
                const bool keep2 = q2 != c;
                p.erase(p.begin() + static_cast<std::ptrdiff_t>(i));
                dirty.erase(dirty.begin() + static_cast<std::ptrdiff_t>(i));
                std::size_t at = i;
                if (keep1) {
                  p.insert(p.begin() + static_cast<std::ptrdiff_t>(at), q1);
                  dirty.insert(dirty.begin() + static_cast<std::ptrdiff_t>(at), 1);
                  ++at;
                }
                if (keep2) {
                  p.insert(p.begin() + static_cast<std::ptrdiff_t>(at), q2);
                  dirty.insert(dirty.begin() + static_cast<std::ptrdiff_t>(at), 1);
                  ++at;
                }
                mark(i - 1);
                mark(at);
                if (keep1 && keep2) {
                  ++result.cuts;
                } else {
                  ++result.moves;
                }
                changed = true;
                i = at;
                continue;
              }
            }
          }
        }
        ++i;
      }
      if (!changed) break;
    }
    result.evaluations = evaluations_;
    result.budget_exhausted = exhausted_;
    // Every change shortened the path; this guard only documents the contract.
    if (length(p) > length(input)) result.path = input;
    return result;
  }

 private:
  // v moved along the projected descent direction to the farthest proven point before the
  // minimum of the (convex) length along that line; v itself when nothing is proven.
  Eigen::Vector3d slide(const Eigen::Vector3d& a, const Eigen::Vector3d& v,
                        const Eigen::Vector3d& c) {
    const double la = (a - v).norm();
    const double lc = (c - v).norm();
    if (la == 0.0 || lc == 0.0) return v;
    Eigen::Vector3d descent = (a - v) / la + (c - v) / lc;
    Eigen::Vector3d away = field_.gradient(v);
    if (away.norm() > 0.0) {
      away.normalize();
      const double inward = descent.dot(away);
      if (inward < 0.0) descent -= inward * away;
    }
    if (descent.norm() < 1e-9) return v;
    const Eigen::Vector3d dir = descent.normalized();
    const auto length_at = [&](double s) {
      const Eigen::Vector3d q = v + s * dir;
      return (q - a).norm() + (c - q).norm();
    };
    // Golden-section search for the minimum on [0, min(la, lc)]: no tests, only arithmetic.
    double lo = 0.0;
    double hi = std::min(la, lc);
    const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
    for (int k = 0; k < 40; ++k) {
      const double m1 = hi - phi * (hi - lo);
      const double m2 = lo + phi * (hi - lo);
      if (length_at(m1) <= length_at(m2)) {
        hi = m2;
      } else {
        lo = m1;
      }
    }
    const double best = 0.5 * (lo + hi);
    if ((la + lc) - length_at(best) < min_gain_) return v;
    const double t = line_search([&](double f) {
      const Eigen::Vector3d q = v + f * best * dir;
      return clear(a, q) && clear(q, c);
    });
    return t > 0.0 ? Eigen::Vector3d(v + t * best * dir) : v;
  }

  bool clear(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    if (evaluations_ >= options_.max_evaluations) {
      exhausted_ = true;
      return false;
    }
    ++evaluations_;
    // See TautOptions::clearance_margin_m.
    return field_.segment_clear(a, b, margin_radius_) && field_.segment_clear(a, b, radius_);
  }

  // The largest s in (0, 1] found feasible: the full step first, then bisection from the current
  // (feasible) s = 0. Feasibility need not be monotone in s; every returned s was tested.
  template <typename Feasible>
  double line_search(Feasible&& feasible) {
    if (feasible(1.0)) return 1.0;
    double lo = 0.0;
    double hi = 1.0;
    for (int k = 0; k < options_.line_search_steps && !exhausted_; ++k) {
      const double mid = 0.5 * (lo + hi);
      if (feasible(mid)) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    return lo;
  }

  const map::DistanceField& field_;
  double radius_;
  double margin_radius_;
  TautOptions options_;
  double min_gain_;
  std::int64_t evaluations_ = 0;
  bool exhausted_ = false;
};

}  // namespace

TautResult tauten(const Path& path, const map::DistanceField& field, double radius_m,
                  const TautOptions& options) {
  return Tautener(field, radius_m, options).run(path);
}

}  // namespace mavnav::path
