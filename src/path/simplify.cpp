#include "mavnav/path/simplify.hpp"

#include "mavnav/path/taut.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace mavnav::path {

bool parse_simplification(const std::string& text, Simplification& out) {
  if (text == "none") {
    out = Simplification::kNone;
  } else if (text == "collinear") {
    out = Simplification::kCollinear;
  } else if (text == "shortcut") {
    out = Simplification::kShortcut;
  } else if (text == "taut") {
    out = Simplification::kTaut;
  } else {
    return false;
  }
  return true;
}

const char* to_string(Simplification s) {
  switch (s) {
    case Simplification::kNone:
      return "none";
    case Simplification::kCollinear:
      return "collinear";
    case Simplification::kShortcut:
      return "shortcut";
    case Simplification::kTaut:
      return "taut";
  }
  return "?";
}

Path remove_collinear(const Path& path, double tolerance_m) {
  if (path.size() <= 2) return path;
  Path out{path.front()};
  for (std::size_t i = 1; i + 1 < path.size(); ++i) {
    const Eigen::Vector3d& a = out.back();
    const Eigen::Vector3d& b = path[i];
    const Eigen::Vector3d& c = path[i + 1];
    const Eigen::Vector3d ac = c - a;
    const double len = ac.norm();
    // Distance of b from the line a–c, and b must lie between a and c.
    const bool between = (b - a).dot(ac) >= 0.0 && (b - c).dot(-ac) >= 0.0;
    const double off = len > 0.0 ? (b - a).cross(ac).norm() / len : (b - a).norm();
    if (between && off <= tolerance_m) continue;
    out.push_back(b);
  }
  out.push_back(path.back());
  return out;
}

namespace {

Path greedy(const Path& path, const map::DistanceField& field, double radius_m) {
  Path out{path.front()};
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    // The farthest j whose segment i→j is clear; i+1 always qualifies for a valid input path.
    std::size_t best = i + 1;
    for (std::size_t j = path.size() - 1; j > i + 1; --j) {
      if (field.segment_clear(path[i], path[j], radius_m)) {
        best = j;
        break;
      }
    }
    out.push_back(path[best]);
    i = best;
  }
  return out;
}

}  // namespace

Path shortcut(const Path& path, const map::DistanceField& field, double radius_m) {
  if (path.size() <= 2) return path;
  const Path forward = greedy(remove_collinear(path), field, radius_m);
  Path reversed(forward.rbegin(), forward.rend());
  Path backward = greedy(reversed, field, radius_m);
  std::reverse(backward.begin(), backward.end());
  // Keep the input's exact endpoints.
  backward.front() = path.front();
  backward.back() = path.back();
  return backward;
}

Path simplify(const Path& path, Simplification how, const map::DistanceField& field,
              double radius_m) {
  switch (how) {
    case Simplification::kNone:
      return path;
    case Simplification::kCollinear:
      return remove_collinear(path);
    case Simplification::kShortcut:
      return shortcut(path, field, radius_m);
    case Simplification::kTaut:
      return tauten(shortcut(path, field, radius_m), field, radius_m).path;
  }
  return path;
}

namespace {

// A lower bound on the clearance of every point of segment a→b: the better of two valid bounds.
// (1) The largest radius the swept-sphere test proves, by bisection between the cell-walk bound and
// the endpoint clearances. (2) Point clearances at samples h apart, less h/2: the distance to a set
// is 1-Lipschitz and every point lies within h/2 of a sample. (2) is often tighter by a tenth of a
// voxel or more where the segment runs diagonally past an edge.
double proven_clearance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const map::DistanceField& field) {
  double lo = field.segment_min_clearance(a, b);
  double hi = std::min(field.clearance(a), field.clearance(b));
  if (!std::isfinite(hi)) return lo;
  hi = std::max(hi, lo);
  for (int i = 0; i < 14 && hi - lo > 1e-4; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (field.segment_clear(a, b, mid)) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const double length = (b - a).norm();
  const double spacing = field.grid().resolution() / 8.0;
  const int intervals = std::max(1, static_cast<int>(std::ceil(length / spacing)));
  const double h = length / intervals;
  double sampled = std::numeric_limits<double>::infinity();
  for (int s = 0; s <= intervals && sampled - h / 2.0 > lo; ++s) {
    sampled = std::min(sampled, field.clearance(a + (b - a) * (double(s) / intervals)));
  }
  return std::max(lo, sampled - h / 2.0);
}

// The sample of a→b (res/4 apart) with the lowest point clearance: where the segment is tightest.
Eigen::Vector3d tightest_point(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const map::DistanceField& field) {
  const int n =
      std::max(1, static_cast<int>(std::ceil((b - a).norm() / (field.grid().resolution() / 4.0))));
  Eigen::Vector3d best = a;
  double lowest = std::numeric_limits<double>::infinity();
  for (int s = 0; s <= n; ++s) {
    const Eigen::Vector3d q = a + (b - a) * (double(s) / n);
    const double c = field.clearance(q);
    if (c < lowest) {
      lowest = c;
      best = q;
    }
  }
  return best;
}

}  // namespace

double length(const Path& path) {
  double total = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) total += (path[i] - path[i - 1]).norm();
  return total;
}

PushAwayResult push_away(const Path& path, const map::DistanceField& field, double radius_m,
                         const PushAwayOptions& options) {
  PushAwayResult result{path, 0};
  Path& p = result.path;
  if (p.size() <= 2 || !(options.preferred_clearance_m > radius_m)) return result;
  const double step = options.step_m > 0.0 ? options.step_m : field.grid().resolution() / 2.0;
  const double max_length = length(path) * (1.0 + std::max(0.0, options.max_lengthening)) + 1e-12;
  double current_length = length(p);
  // Proven clearance of each segment, kept current as waypoints move.
  std::vector<double> segment(p.size() - 1);
  for (std::size_t i = 0; i + 1 < p.size(); ++i)
    segment[i] = proven_clearance(p[i], p[i + 1], field);
  const double pref = options.preferred_clearance_m;
  const auto local = [&](std::size_t i) { return std::min(segment[i - 1], segment[i]); };
  // Lowest first (water filling): the length budget goes to the tightest spot, not to whichever
  // waypoint comes first. A waypoint that cannot move stays skipped until a neighbour moves.
  std::vector<char> stuck(p.size(), 0);
  for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
    std::size_t i = 0;
    for (std::size_t j = 1; j + 1 < p.size(); ++j) {
      if (!stuck[j] && local(j) < pref && (i == 0 || local(j) < local(i))) i = j;
    }
    if (i == 0) break;
    // Progress is the capped sum of the two clearances: one segment may rise while the other,
    // pinned by the next waypoint, holds — but the lower of the two never drops.
    const double lowest = local(i);
    const double progress = std::min(segment[i - 1], pref) + std::min(segment[i], pref);
    // Candidates: away from the obstacle the waypoint is nearest to, or from the one its tighter
    // segments pass closest to (often another edge), at three step sizes; then, where those fail
    // (the gradient of a diagonal edge is a poor guide), the 26 lattice directions. The first
    // gradient candidate that qualifies is taken, else the best lattice one.
    const Eigen::Vector3d gradients[] = {field.gradient(p[i]),
                                         field.gradient(tightest_point(p[i - 1], p[i], field)),
                                         field.gradient(tightest_point(p[i], p[i + 1], field))};
    double best_score = progress + 1e-6;
    Eigen::Vector3d best_candidate = p[i];
    double best_before = 0.0, best_after = 0.0, best_length = 0.0;
    const auto consider = [&](const Eigen::Vector3d& candidate) {
      const double new_length = current_length - (p[i] - p[i - 1]).norm() -
                                (p[i + 1] - p[i]).norm() + (candidate - p[i - 1]).norm() +
                                (p[i + 1] - candidate).norm();
      if (new_length > max_length) return;
      const double before = proven_clearance(p[i - 1], candidate, field);
      const double after = proven_clearance(candidate, p[i + 1], field);
      const double score = std::min(before, pref) + std::min(after, pref);
      if (std::min(before, after) < lowest || score <= best_score) return;
      if (!field.segment_clear(p[i - 1], candidate, radius_m) ||
          !field.segment_clear(candidate, p[i + 1], radius_m)) {
        return;
      }
      best_score = score;
      best_candidate = candidate;
      best_before = before;
      best_after = after;
      best_length = new_length;
    };
    for (int t = 0; t < 9 && best_candidate == p[i]; ++t) {
      const Eigen::Vector3d& g = gradients[t / 3];
      if (g.norm() > 1e-9) consider(p[i] + step / double(1 << (t % 3)) * g.normalized());
    }
    for (int d = 0; d < 27 && best_candidate == p[i]; ++d) {
      const int dx = d % 3 - 1, dy = (d / 3) % 3 - 1, dz = d / 9 - 1;  // the 3×3×3 lattice
      const Eigen::Vector3d direction{double(dx), double(dy), double(dz)};
      if (d != 13) consider(p[i] + step * direction.normalized());
    }
    const bool moved = best_candidate != p[i];
    if (moved) {
      p[i] = best_candidate;
      segment[i - 1] = best_before;
      segment[i] = best_after;
      current_length = best_length;
      ++result.moves;
    }
    if (moved) {
      stuck[i - 1] = stuck[i + 1] = 0;
    } else {
      stuck[i] = 1;
    }
  }
  return result;
}

PathMetrics measure(const Path& path, const map::DistanceField& field) {
  PathMetrics m;
  m.waypoints = static_cast<int>(path.size());
  if (path.empty()) return m;
  double lowest = std::numeric_limits<double>::infinity();
  double sum = 0.0;
  int samples = 0;
  const double step = field.grid().resolution() / 2.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector3d d = path[i] - path[i - 1];
    m.length_m += d.norm();
    lowest = std::min(lowest, proven_clearance(path[i - 1], path[i], field));
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / step)));
    for (int s = 0; s < n; ++s) {
      const double c = field.clearance(path[i - 1] + d * (double(s) / n));
      if (std::isfinite(c)) {
        sum += c;
        ++samples;
      }
    }
    if (i + 1 < path.size()) {
      const Eigen::Vector3d e = path[i + 1] - path[i];
      if (d.norm() > 0.0 && e.norm() > 0.0) {
        m.total_turn_rad += std::acos(std::clamp(d.dot(e) / (d.norm() * e.norm()), -1.0, 1.0));
      }
    }
  }
  if (path.size() == 1) lowest = field.clearance(path.front());
  m.min_clearance_m = lowest;
  m.mean_clearance_m = samples > 0 ? sum / samples : lowest;
  return m;
}

std::string verify(const Path& path, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                   const map::DistanceField& field, double radius_m, double snap_distance_m) {
  if (path.size() < 2) return "path has fewer than two points";
  if (path.front() != start) return "path does not begin at the start";
  if (path.back() != goal) return "path does not end at the goal";
  if (!std::isfinite(radius_m) || radius_m < 0.0) return "the radius is not a finite number >= 0";
  // A snap leg joins an endpoint that is itself too close to obstacles; the rest keeps the radius.
  const auto snap_leg = [&](const Eigen::Vector3d& end, const Eigen::Vector3d& next) {
    if (!(snap_distance_m > 0.0) || field.segment_clear(end, next, radius_m)) return false;
    const double slack = 1e-9 * field.grid().resolution();
    if ((next - end).norm() > snap_distance_m + slack) return false;
    return field.clearance(end) <= 0.0 || field.segment_clear(end, next, 0.0);
  };
  for (std::size_t i = 1; i < path.size(); ++i) {
    if ((i == 1 && snap_leg(path[0], path[1])) ||
        (i + 1 == path.size() && snap_leg(path[i], path[i - 1]))) {
      continue;
    }
    if (!field.segment_clear(path[i - 1], path[i], radius_m)) {
      std::ostringstream s;
      s << "segment " << i << " (" << path[i - 1].transpose() << ") -> (" << path[i].transpose()
        << ") comes closer than " << radius_m << " m to an obstacle";
      return s.str();
    }
  }
  return {};
}

}  // namespace mavnav::path
