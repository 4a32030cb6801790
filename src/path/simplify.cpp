#include "mavnav/path/simplify.hpp"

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
  }
  return path;
}

namespace {

// The largest clearance the swept-sphere test proves for segment a→b, found by bisection between
// the cell-walk lower bound and the endpoint clearances (tighter than the walk's bound alone).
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
  return lo;
}

}  // namespace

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
                   const map::DistanceField& field, double radius_m) {
  if (path.size() < 2) return "path has fewer than two points";
  if (path.front() != start) return "path does not begin at the start";
  if (path.back() != goal) return "path does not end at the goal";
  for (std::size_t i = 1; i < path.size(); ++i) {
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
