#include "mavnav/traj/min_snap.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "mavnav/core/error.hpp"

namespace mavnav::traj {
namespace {

constexpr int kMaxDerivative = 6;
constexpr int kMaxFree = kMaxDerivative;
constexpr int kMaxEnd = kMaxDerivative + 1;
constexpr int kMaxPiece = 2 * kMaxEnd;
// Consecutive waypoints closer than this are one waypoint.
constexpr double kDuplicateDistance = 1e-6;

using PieceMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxPiece, kMaxPiece>;
using FreeMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxFree, kMaxFree>;
using FreeRhs = Eigen::Matrix<double, Eigen::Dynamic, kDimensions, 0, kMaxFree, kDimensions>;
using EndStates = Eigen::Matrix<double, Eigen::Dynamic, kDimensions, 0, kMaxEnd, kDimensions>;
using PieceStates = Eigen::Matrix<double, Eigen::Dynamic, kDimensions, 0, kMaxPiece, kDimensions>;

double falling_factorial(int m, int j) {
  double f = 1.0;
  for (int i = 0; i < j; ++i) f *= m - i;
  return f;
}

// What does not depend on the durations, for minimised derivative k on normalised time τ ∈ [0,1]:
// pieces of N = 2(k+1) coefficients are fixed by derivatives 0..k at both ends (A·c = d̃), and
// the cost ∫₀¹ (p⁽ᵏ⁾)² dτ = d̃ᵀ·H·d̃ with H = A⁻ᵀ·Q·A⁻¹.
struct Basis {
  int derivative = 0;
  int end_count = 0;     // k + 1
  int coefficients = 0;  // 2(k + 1)
  PieceMatrix a_inverse;
  PieceMatrix cost;
};

Basis make_basis(int k) {
  Basis b;
  b.derivative = k;
  b.end_count = k + 1;
  b.coefficients = 2 * (k + 1);
  const int n = b.end_count;
  const int count = b.coefficients;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(count, count);
  for (int j = 0; j < n; ++j) {
    a(j, j) = falling_factorial(j, j);
    for (int m = j; m < count; ++m) a(n + j, m) = falling_factorial(m, j);
  }
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(count, count);
  for (int r = k; r < count; ++r) {
    for (int c = k; c < count; ++c) {
      q(r, c) = falling_factorial(r, k) * falling_factorial(c, k) / (r + c - 2 * k + 1);
    }
  }
  const Eigen::MatrixXd a_inverse = a.fullPivLu().inverse();
  Eigen::MatrixXd h = a_inverse.transpose() * q * a_inverse;
  h = 0.5 * (h + h.transpose()).eval();
  b.a_inverse = a_inverse;
  b.cost = h;
  return b;
}

const Basis& basis(int k) {
  static const std::array<Basis, kMaxDerivative + 1> bases = [] {
    std::array<Basis, kMaxDerivative + 1> all;
    for (int d = 1; d <= kMaxDerivative; ++d) all[d] = make_basis(d);
    return all;
  }();
  return bases[k];
}

// Cost matrix of one piece in real end derivatives: H(a,b)·T^(1 − 2k + j(a) + j(b)).
void piece_cost(const Basis& b, double duration, PieceMatrix& out) {
  const int n = b.end_count;
  const int count = b.coefficients;
  std::array<double, 2 * kMaxEnd + 1> powers{};
  powers[0] = 1.0;
  for (int i = 1; i <= 2 * b.derivative; ++i) powers[i] = powers[i - 1] * duration;
  const double front = std::pow(duration, 1 - 2 * b.derivative);
  out.resize(count, count);
  for (int r = 0; r < count; ++r) {
    for (int c = 0; c < count; ++c) out(r, c) = b.cost(r, c) * front * powers[r % n + c % n];
  }
}

// Fits the normalised coefficients of every piece from the joints' end derivatives (given in a
// time unit in which the piece lasts `scaled_duration`).
void fill_coefficients(const Basis& b, const std::vector<EndStates>& joints,
                       const std::vector<double>& scaled_durations, std::vector<double>& out) {
  const int n = b.end_count;
  const int count = b.coefficients;
  out.assign(scaled_durations.size() * kDimensions * count, 0.0);
  PieceStates ends(count, kDimensions);
  for (std::size_t i = 0; i < scaled_durations.size(); ++i) {
    double power = 1.0;
    for (int m = 0; m < n; ++m) {
      ends.row(m) = joints[i].row(m) * power;
      ends.row(n + m) = joints[i + 1].row(m) * power;
      power *= scaled_durations[i];
    }
    const PieceStates c = b.a_inverse * ends;
    for (int d = 0; d < kDimensions; ++d) {
      for (int m = 0; m < count; ++m) out[(i * kDimensions + d) * count + m] = c(m, d);
    }
  }
}

// ---- limits -------------------------------------------------------------------------------

struct Limits {
  double speed = 0.0;
  double acceleration = 0.0;
  double thrust_n = 0.0;
  double tilt_rad = 0.0;
  double body_rate = 0.0;
  double mass = 0.0;
};

struct Flight {
  double speed = 0.0;
  double acceleration = 0.0;
  double thrust_n = 0.0;
  double tilt_rad = 0.0;
  double body_rate = 0.0;
};

Flight flight_at(const TrajectorySample& s, double mass) {
  Flight f;
  f.speed = s.velocity.norm();
  f.acceleration = s.acceleration.norm();
  const Eigen::Vector3d specific = s.acceleration + Eigen::Vector3d(0.0, 0.0, kGravity);
  const double norm = specific.norm();
  f.thrust_n = mass * norm;
  f.tilt_rad = std::atan2(specific.head<2>().norm(), specific.z());
  if (norm < 1e-9) {
    f.body_rate = std::numeric_limits<double>::infinity();
    return f;
  }
  const Eigen::Vector3d z_body = specific / norm;
  // Differential flatness: the thrust axis turns at ż_b = ȷ⊥ / |a + g ẑ|; yaw rate adds about
  // the body axis, in proportion to how upright the body is.
  const Eigen::Vector3d jerk_perp = s.jerk - s.jerk.dot(z_body) * z_body;
  const double roll_pitch = jerk_perp.norm() / norm;
  const double yaw = s.yaw_rate_rad_s * z_body.z();
  f.body_rate = std::sqrt(roll_pitch * roll_pitch + yaw * yaw);
  return f;
}

// How much faster than allowed a sample is, as the factor by which stretching time would just
// meet each limit (speed scales with 1/s, acceleration and tilt roughly 1/s², body rate 1/s³).
double demand_ratio(const Flight& f, const Limits& l) {
  const double hover = l.mass * kGravity;
  double r = f.speed / l.speed;
  r = std::max(r, std::sqrt(f.acceleration / l.acceleration));
  r = std::max(r, std::sqrt(std::max(0.0, f.thrust_n - hover) / (l.thrust_n - hover)));
  r = std::max(r, std::sqrt(f.tilt_rad / l.tilt_rad));
  r = std::max(r, std::cbrt(f.body_rate / l.body_rate));
  return r;
}

struct Scan {
  double worst = 0.0;  // max demand ratio
  TrajectoryMetrics metrics;
};

// Samples every piece at ≥ `min_samples` + 1 points no more than `max_step` apart; per-piece
// ratios go to `piece_ratio` when given.
Scan scan(const Trajectory& trajectory, const Limits& limits, double max_step, int min_samples,
          std::vector<double>* piece_ratio) {
  Scan out;
  if (piece_ratio != nullptr) piece_ratio->assign(trajectory.segment_count(), 0.0);
  for (int i = 0; i < trajectory.segment_count(); ++i) {
    const double duration = trajectory.segment_duration(i);
    const double start = trajectory.segment_start(i);
    const int steps = std::max(min_samples, static_cast<int>(std::ceil(duration / max_step)));
    double worst = 0.0;
    for (int s = 0; s <= steps; ++s) {
      // Sample strictly inside [start, start + duration] so every sample lands on piece i.
      const double t = start + duration * (static_cast<double>(s) / steps);
      const Flight f =
          flight_at(trajectory.sample(std::min(t, trajectory.duration())), limits.mass);
      worst = std::max(worst, demand_ratio(f, limits));
      TrajectoryMetrics& m = out.metrics;
      m.max_speed_m_s = std::max(m.max_speed_m_s, f.speed);
      m.max_acceleration_m_s2 = std::max(m.max_acceleration_m_s2, f.acceleration);
      m.max_thrust_n = std::max(m.max_thrust_n, f.thrust_n);
      m.max_tilt_rad = std::max(m.max_tilt_rad, f.tilt_rad);
      m.max_body_rate_rad_s = std::max(m.max_body_rate_rad_s, f.body_rate);
    }
    if (piece_ratio != nullptr) (*piece_ratio)[i] = worst;
    out.worst = std::max(out.worst, worst);
  }
  out.metrics.duration_s = trajectory.duration();
  out.metrics.segments = trajectory.segment_count();
  return out;
}

// ---- clearance ----------------------------------------------------------------------------

struct Violation {
  int segment = -1;
  double time_s = 0.0;
  double clearance = std::numeric_limits<double>::infinity();
};

struct ClearanceScan {
  double min_clearance = std::numeric_limits<double>::infinity();
  std::vector<Violation> violations;  // at most one (the worst) per piece
};

// Consecutive samples no further apart than `spacing` (by the speed bound) are joined by chords;
// the curve stays within Δt²·a_bound/8 of its chord, so chord clearance minus that is a lower
// bound for the curve.
ClearanceScan scan_clearance(const Trajectory& trajectory, const map::DistanceField& field,
                             double radius, double spacing, double speed_bound,
                             double acceleration_bound) {
  ClearanceScan out;
  const double max_dt = std::min(spacing / std::max(speed_bound, 1e-6), 0.05);
  for (int i = 0; i < trajectory.segment_count(); ++i) {
    const double duration = trajectory.segment_duration(i);
    const double start = trajectory.segment_start(i);
    const int steps = std::max(1, static_cast<int>(std::ceil(duration / max_dt)));
    const double dt = duration / steps;
    const double sag = dt * dt * acceleration_bound / 8.0;
    Violation worst;
    worst.segment = i;
    Eigen::Vector3d previous = trajectory.sample(start).position;
    for (int s = 1; s <= steps; ++s) {
      const double t =
          std::min(start + duration * (static_cast<double>(s) / steps), trajectory.duration());
      const Eigen::Vector3d p = trajectory.sample(t).position;
      const double c = field.segment_min_clearance(previous, p) - sag;
      out.min_clearance = std::min(out.min_clearance, c);
      if (c < radius && c < worst.clearance) {
        worst.clearance = c;
        worst.time_s = t - 0.5 * dt;
      }
      previous = p;
    }
    if (std::isfinite(worst.clearance)) out.violations.push_back(worst);
  }
  return out;
}

// ---- the planner --------------------------------------------------------------------------

void require(bool condition, const std::string& message) {
  if (!condition) throw Error(ErrorKind::kBadInput, "trajectory options: " + message);
}

void validate(const TrajectoryOptions& o) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  require(positive(o.max_speed_m_s), "max speed must be a positive number");
  require(positive(o.max_acceleration_m_s2), "max acceleration must be a positive number");
  require(o.minimised_derivative >= 1 && o.minimised_derivative <= kMaxDerivative,
          "minimised derivative must be in [1, 6]");
  require(positive(o.sample_rate_hz), "sample rate must be positive");
  require(std::isfinite(o.clearance_radius_m) && o.clearance_radius_m >= 0.0,
          "clearance radius must be ≥ 0");
  require(o.max_resolves >= 0 && o.max_resolves <= 10'000, "re-solve budget must be in [0, 1e4]");
  require(o.time_allocation_iterations >= 1 && o.time_allocation_iterations <= 10'000,
          "time allocation iterations must be in [1, 1e4]");
  require(positive(o.max_segment_length_m), "max segment length must be positive");
  require(positive(o.limit_check_step_s), "limit check step must be positive");
  require(positive(o.clearance_check_spacing_m), "clearance check spacing must be positive");
  require(std::isfinite(o.limit_margin) && o.limit_margin >= 0.0 && o.limit_margin < 0.5,
          "limit margin must be in [0, 0.5)");
  require(positive(o.thrust_limit_fraction) && o.thrust_limit_fraction <= 1.0,
          "thrust limit fraction must be in (0, 1]");
  require(o.start_velocity.allFinite() && o.start_acceleration.allFinite(),
          "start velocity and acceleration must be finite");
  require(std::isfinite(o.start_yaw_rad), "start yaw must be finite");
  const VehicleParams& v = o.vehicle;
  require(positive(v.total_mass_kg()) && positive(v.max_thrust_n()),
          "vehicle mass and thrust must be positive");
  require(positive(v.max_tilt_rad) && v.max_tilt_rad < 1.5707963267948966,
          "vehicle max tilt must be in (0, π/2)");
  require(positive(v.max_body_rate_rad_s), "vehicle max body rate must be positive");
}

double wrap_angle(double a) {
  return std::remainder(a, 2.0 * 3.14159265358979323846);
}

// Yaw at each waypoint; consecutive values differ by at most π so the polynomial turns the
// short way.
std::vector<double> waypoint_yaws(const std::vector<Eigen::Vector3d>& points,
                                  const TrajectoryOptions& o) {
  std::vector<double> yaw(points.size(), o.start_yaw_rad);
  if (o.yaw_mode == YawMode::kConstant || points.size() < 2) return yaw;
  // Heading of each segment; (near-)vertical segments keep the one before.
  std::vector<double> heading(points.size() - 1);
  double previous = o.start_yaw_rad;
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    const Eigen::Vector3d d = points[i + 1] - points[i];
    if (d.head<2>().norm() > 1e-3 * d.norm()) {
      previous += wrap_angle(std::atan2(d.y(), d.x()) - previous);
    }
    heading[i] = previous;
  }
  // Corners face the bisector of the two headings, so a turn spreads over both pieces.
  yaw[0] = o.start_yaw_rad;  // the vehicle turns from where it points
  for (std::size_t j = 1; j + 1 < points.size(); ++j) {
    yaw[j] = 0.5 * (heading[j - 1] + heading[j]);
  }
  yaw.back() = heading.back();
  return yaw;
}

std::vector<Eigen::Vector4d> with_yaw(const std::vector<Eigen::Vector3d>& points,
                                      const TrajectoryOptions& o) {
  const std::vector<double> yaw = waypoint_yaws(points, o);
  std::vector<Eigen::Vector4d> out(points.size());
  for (std::size_t j = 0; j < points.size(); ++j) out[j] << points[j], yaw[j];
  return out;
}

struct Allocation {
  bool feasible = false;
  std::string reason;
  Trajectory trajectory;
  Scan check;
};

// Durations of the pieces along a speed profile: at most `cruise`, |dv/dt| ≤ `acceleration`,
// at rest at the end, `start_speed` at the start, and at corners at most `cruise`·κ^(θ/90°) for a
// turn of θ (κ = `corner_fraction`: the speed kept through a right angle).
std::vector<double> profile_times(const std::vector<Eigen::Vector4d>& points, double cruise,
                                  double acceleration, double corner_fraction, double start_speed) {
  const std::size_t count = points.size();
  std::vector<double> length(count - 1);
  for (std::size_t i = 0; i + 1 < count; ++i) {
    length[i] = (points[i + 1].head<3>() - points[i].head<3>()).norm();
  }
  std::vector<double> speed(count, cruise);
  speed[0] = std::min(start_speed, cruise);
  speed[count - 1] = 0.0;
  for (std::size_t i = 1; i + 1 < count; ++i) {
    const Eigen::Vector3d in = points[i].head<3>() - points[i - 1].head<3>();
    const Eigen::Vector3d out = points[i + 1].head<3>() - points[i].head<3>();
    const double cosine = std::clamp(in.dot(out) / (in.norm() * out.norm()), -1.0, 1.0);
    const double turn = std::acos(cosine) / 1.5707963267948966;
    speed[i] = cruise * std::pow(corner_fraction, turn);
  }
  for (std::size_t i = 1; i < count; ++i) {
    speed[i] = std::min(
        speed[i], std::sqrt(speed[i - 1] * speed[i - 1] + 2.0 * acceleration * length[i - 1]));
  }
  for (std::size_t i = count - 1; i-- > 0;) {
    speed[i] =
        std::min(speed[i], std::sqrt(speed[i + 1] * speed[i + 1] + 2.0 * acceleration * length[i]));
  }
  std::vector<double> times(count - 1);
  for (std::size_t i = 0; i + 1 < count; ++i) {
    const double v0 = speed[i];
    const double v1 = speed[i + 1];
    const double peak =
        std::min(cruise, std::sqrt((2.0 * acceleration * length[i] + v0 * v0 + v1 * v1) / 2.0));
    const double ramps = (2.0 * peak * peak - v0 * v0 - v1 * v1) / (2.0 * acceleration);
    const double t = (2.0 * peak - v0 - v1) / acceleration +
                     std::max(0.0, length[i] - ramps) / std::max(peak, 1e-9);
    // A piece can never be shorter than cruising over it.
    times[i] = std::max(t, length[i] / cruise);
  }
  return times;
}

struct Candidate {
  std::vector<double> times;
  double stretch = std::numeric_limits<double>::infinity();   // worst demand ratio
  double duration = std::numeric_limits<double>::infinity();  // after stretching
};

void evaluate(const std::vector<Eigen::Vector4d>& points, Candidate& c, const Limits& limits,
              const StartState& start, const TrajectoryOptions& o, std::vector<double>* ratio) {
  const Trajectory t = solve_min_derivative(points, c.times, o.minimised_derivative, start);
  c.stretch = scan(t, limits, 0.1, 16, ratio).worst;
  c.duration = std::max(c.stretch, 1e-3) * t.duration();
}

// Time allocation. The minimum-snap curve through densely spaced path points follows the timing
// it is given, so the times come from a speed profile whose ramp acceleration and corner speed
// are searched (golden section, coordinate-wise) for the shortest duration after stretching the
// result onto the limits; per-piece scaling by each piece's own demand ratio then refines it,
// keeping only improvements. Finally uniform stretching until the dense check passes (exact for
// rest-to-rest: speed scales with 1/s, acceleration with 1/s², jerk with 1/s³).
Allocation allocate_times(const std::vector<Eigen::Vector4d>& points, const Limits& limits,
                          const StartState& start, const TrajectoryOptions& o) {
  Allocation out;
  const double start_speed = start.velocity.head<3>().norm();
  int budget = o.time_allocation_iterations;
  auto shape = [&](double accel_fraction, double corner_fraction) {
    Candidate c;
    c.times = profile_times(points, limits.speed, accel_fraction * limits.acceleration,
                            corner_fraction, start_speed);
    evaluate(points, c, limits, start, o, nullptr);
    --budget;
    return c;
  };
  Candidate best;
  double accel_fraction = 0.6;
  double corner_fraction = 0.5;
  auto keep = [&](Candidate&& c) {
    if (c.duration < best.duration) best = std::move(c);
  };
  // Golden-section search of one profile parameter on [lo, hi] (unimodal in practice).
  auto search = [&](bool on_accel, double lo, double hi, int evaluations) {
    constexpr double kInvPhi = 0.6180339887498949;
    double x1 = hi - kInvPhi * (hi - lo);
    double x2 = lo + kInvPhi * (hi - lo);
    auto at = [&](double x) {
      Candidate c = on_accel ? shape(x, corner_fraction) : shape(accel_fraction, x);
      const double d = c.duration;
      keep(std::move(c));
      return d;
    };
    double f1 = at(x1);
    double f2 = at(x2);
    for (int e = 2; e < evaluations && budget > 0; ++e) {
      if (f1 <= f2) {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - kInvPhi * (hi - lo);
        f1 = at(x1);
      } else {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + kInvPhi * (hi - lo);
        f2 = at(x2);
      }
    }
    const double x = f1 <= f2 ? x1 : x2;
    (on_accel ? accel_fraction : corner_fraction) = x;
  };
  keep(shape(accel_fraction, corner_fraction));
  const int per_search = std::max(2, std::min(10, budget / 4));
  search(true, 0.15, 1.5, per_search);
  search(false, 0.02, 1.0, per_search);
  search(true, 0.15, 1.5, per_search);
  std::vector<double> ratio;
  while (budget-- > 0) {
    Candidate c;
    c.times = best.times;
    evaluate(points, c, limits, start, o, &ratio);
    // Stretch onto the limits first so that each piece's ratio says how much room it has.
    for (std::size_t i = 0; i < c.times.size(); ++i) {
      c.times[i] *= c.stretch * std::clamp(std::sqrt(ratio[i] / c.stretch), 0.7, 1.3);
    }
    evaluate(points, c, limits, start, o, nullptr);
    if (c.duration >= best.duration * (1.0 - 1e-4)) break;
    best = std::move(c);
  }

  std::vector<double> times = best.times;
  const double first = std::isfinite(best.stretch) ? std::max(best.stretch, 1e-3) : 1.0;
  for (double& t : times) t *= first;
  constexpr int kStretchBudget = 30;
  for (int round = 0; round < kStretchBudget; ++round) {
    out.trajectory = solve_min_derivative(points, times, o.minimised_derivative, start);
    out.check = scan(out.trajectory, limits, o.limit_check_step_s, 64, nullptr);
    if (out.check.worst <= 1.0) {
      out.feasible = true;
      return out;
    }
    const double stretch = std::min(out.check.worst * (1.0 + 1e-3), 4.0);
    for (double& t : times) t *= stretch;
  }
  out.reason = "time allocation did not meet the speed/acceleration/vehicle limits within " +
               std::to_string(kStretchBudget) + " stretching rounds (worst demand " +
               std::to_string(out.check.worst) + "× the limits)";
  return out;
}

TrajectoryResult failure(TrajectoryStatus status, std::string reason, TrajectoryMetrics metrics,
                         std::chrono::steady_clock::time_point started) {
  TrajectoryResult r;
  r.status = status;
  r.reason = std::move(reason);
  r.metrics = metrics;
  r.metrics.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return r;
}

}  // namespace

const char* to_string(TrajectoryStatus status) {
  switch (status) {
    case TrajectoryStatus::kOk:
      return "ok";
    case TrajectoryStatus::kInfeasible:
      return "infeasible";
    case TrajectoryStatus::kClearanceFailed:
      return "clearance_failed";
  }
  return "unknown";
}

Trajectory solve_min_derivative(const std::vector<Eigen::Vector4d>& points,
                                const std::vector<double>& durations, int minimised_derivative,
                                const StartState& start) {
  if (minimised_derivative < 1 || minimised_derivative > kMaxDerivative) {
    throw Error(ErrorKind::kBadInput, "trajectory: minimised derivative must be in [1, 6]");
  }
  if (durations.empty() || points.size() != durations.size() + 1) {
    throw Error(ErrorKind::kBadInput, "trajectory: need one more point than durations, got " +
                                          std::to_string(points.size()) + " and " +
                                          std::to_string(durations.size()));
  }
  double total = 0.0;
  for (const double d : durations) {
    if (!std::isfinite(d) || d <= 0.0) {
      throw Error(ErrorKind::kBadInput, "trajectory: durations must be positive and finite");
    }
    total += d;
  }
  for (const auto& p : points) {
    if (!p.allFinite()) throw Error(ErrorKind::kBadInput, "trajectory: non-finite waypoint");
  }
  if (!start.velocity.allFinite() || !start.acceleration.allFinite()) {
    throw Error(ErrorKind::kBadInput, "trajectory: non-finite start state");
  }
  const Basis& b = basis(minimised_derivative);
  const int k = b.derivative;
  const int n = b.end_count;
  const std::size_t pieces = durations.size();

  // Solve in a time unit of the mean piece duration, so that the cost entries (powers of T up
  // to 2k) stay near 1 however long the trajectory is.
  const double unit = total / static_cast<double>(pieces);
  std::vector<double> scaled(pieces);
  for (std::size_t i = 0; i < pieces; ++i) scaled[i] = durations[i] / unit;

  std::vector<EndStates> joints(pieces + 1, EndStates::Zero(n, kDimensions));
  for (std::size_t j = 0; j <= pieces; ++j) joints[j].row(0) = points[j].transpose();
  if (n > 1) joints[0].row(1) = start.velocity.transpose() * unit;
  if (n > 2) joints[0].row(2) = start.acceleration.transpose() * unit * unit;

  if (pieces > 1) {
    // Stationarity in the free derivatives 1..k of the inner joints: block tridiagonal, SPD,
    // solved by block Cholesky-Thomas elimination with one factor shared by all dimensions.
    const std::size_t inner = pieces - 1;
    std::vector<PieceMatrix> cost(pieces);
    for (std::size_t i = 0; i < pieces; ++i) piece_cost(b, scaled[i], cost[i]);
    std::vector<Eigen::LLT<FreeMatrix>> factor(inner);
    std::vector<FreeMatrix> gain(inner);  // B'⁻¹·C, for back substitution
    std::vector<FreeRhs> y(inner);
    FreeMatrix carry_matrix;
    FreeRhs carry_rhs;
    for (std::size_t jj = 0; jj < inner; ++jj) {
      const std::size_t j = jj + 1;  // joint index
      const PieceMatrix& before = cost[j - 1];
      const PieceMatrix& after = cost[j];
      FreeMatrix diag = before.block(n + 1, n + 1, k, k) + after.block(1, 1, k, k);
      FreeRhs rhs = -(
          before.block(n + 1, 0, k, n) * joints[j - 1] + before.block(n + 1, n, k, n) * joints[j] +
          after.block(1, 0, k, n) * joints[j] + after.block(1, n, k, n) * joints[j + 1]);
      if (jj > 0) {
        diag -= carry_matrix;
        rhs -= carry_rhs;
      }
      factor[jj].compute(diag);
      if (factor[jj].info() != Eigen::Success) {
        throw Error(ErrorKind::kBadInput, "trajectory: ill-conditioned segment durations");
      }
      y[jj] = factor[jj].solve(rhs);
      if (jj + 1 < inner) {
        const FreeMatrix coupling = after.block(1, n + 1, k, k);
        gain[jj] = factor[jj].solve(coupling);
        carry_matrix = coupling.transpose() * gain[jj];
        carry_rhs = coupling.transpose() * y[jj];
      }
    }
    FreeRhs next = y[inner - 1];
    joints[inner].block(1, 0, k, kDimensions) = next;
    for (std::size_t jj = inner - 1; jj-- > 0;) {
      next = y[jj] - gain[jj] * next;
      joints[jj + 1].block(1, 0, k, kDimensions) = next;
    }
  }
  std::vector<double> coefficients;
  fill_coefficients(b, joints, scaled, coefficients);
  return Trajectory(b.coefficients, durations, std::move(coefficients));
}

TrajectoryMetrics measure_trajectory(const Trajectory& trajectory, const VehicleParams& vehicle,
                                     double max_step_s) {
  if (!std::isfinite(max_step_s) || max_step_s <= 0.0) {
    throw Error(ErrorKind::kBadInput, "measure_trajectory: step must be positive");
  }
  Limits unit;
  unit.speed = unit.acceleration = unit.tilt_rad = unit.body_rate = 1.0;
  unit.mass = vehicle.total_mass_kg();
  unit.thrust_n = unit.mass * kGravity + 1.0;
  TrajectoryMetrics m = scan(trajectory, unit, max_step_s, 1, nullptr).metrics;
  if (trajectory.empty()) {
    m.max_thrust_n = unit.mass * kGravity;
  }
  return m;
}

double bang_bang_lower_bound(double path_length, double max_speed, double max_acceleration) {
  if (path_length <= 0.0) return 0.0;
  if (path_length >= max_speed * max_speed / max_acceleration) {
    return path_length / max_speed + max_speed / max_acceleration;
  }
  return 2.0 * std::sqrt(path_length / max_acceleration);
}

TrajectoryResult generate_trajectory(const std::vector<Eigen::Vector3d>& waypoints,
                                     const map::DistanceField* field,
                                     const TrajectoryOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  validate(options);
  if (waypoints.empty()) throw Error(ErrorKind::kBadInput, "trajectory: no waypoints");
  std::vector<Eigen::Vector3d> path;
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    if (!waypoints[i].allFinite()) {
      throw Error(ErrorKind::kBadInput,
                  "trajectory: waypoint " + std::to_string(i) + " is not finite");
    }
    if (path.empty() || (waypoints[i] - path.back()).norm() > kDuplicateDistance) {
      path.push_back(waypoints[i]);
    }
  }
  TrajectoryMetrics base;
  for (std::size_t i = 1; i < path.size(); ++i)
    base.path_length_m += (path[i] - path[i - 1]).norm();
  base.lower_bound_s = bang_bang_lower_bound(base.path_length_m, options.max_speed_m_s,
                                             options.max_acceleration_m_s2);
  base.min_clearance_m = std::numeric_limits<double>::infinity();

  const double margin = 1.0 - options.limit_margin;
  Limits limits;
  limits.mass = options.vehicle.total_mass_kg();
  limits.speed = options.max_speed_m_s * margin;
  limits.acceleration = options.max_acceleration_m_s2 * margin;
  limits.thrust_n = options.vehicle.max_thrust_n() * options.thrust_limit_fraction * margin;
  limits.tilt_rad = options.vehicle.max_tilt_rad * margin;
  limits.body_rate = options.vehicle.max_body_rate_rad_s * margin;
  if (limits.thrust_n <= limits.mass * kGravity) {
    return failure(TrajectoryStatus::kInfeasible,
                   "the vehicle's thrust limit does not exceed its weight", base, started);
  }
  if (options.start_velocity.norm() > limits.speed ||
      options.start_acceleration.norm() > limits.acceleration) {
    return failure(TrajectoryStatus::kInfeasible,
                   "the start velocity or acceleration already exceeds the limits", base, started);
  }
  if (field != nullptr) {
    for (std::size_t i = 0; i < path.size(); ++i) {
      const double c = field->clearance(path[i]);
      if (c < options.clearance_radius_m) {
        return failure(TrajectoryStatus::kClearanceFailed,
                       "waypoint " + std::to_string(i) + " has clearance " + std::to_string(c) +
                           " m, below the radius " + std::to_string(options.clearance_radius_m) +
                           " m",
                       base, started);
      }
    }
  }
  const bool moving_start =
      options.start_velocity.squaredNorm() > 0.0 || options.start_acceleration.squaredNorm() > 0.0;
  if (path.size() == 1) {
    if (moving_start) {
      return failure(TrajectoryStatus::kInfeasible,
                     "a single waypoint cannot be reached from a moving start", base, started);
    }
    TrajectoryResult r;
    r.status = TrajectoryStatus::kOk;
    r.trajectory = Trajectory::stationary(path[0], options.start_yaw_rad);
    r.waypoints = path;
    r.metrics = base;
    r.metrics.max_thrust_n = limits.mass * kGravity;
    if (field != nullptr) r.metrics.min_clearance_m = field->clearance(path[0]);
    r.metrics.solve_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started)
            .count();
    return r;
  }

  // Split long segments into equal pieces.
  std::vector<Eigen::Vector3d> points{path[0]};
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double length = (path[i] - path[i - 1]).norm();
    // At least one piece: a segment shorter than 1e-9 of the maximum length would round to 0.
    const int pieces = std::max(
        1,
        static_cast<int>(std::min(1e5, std::ceil(length / options.max_segment_length_m - 1e-9))));
    for (int p = 1; p <= pieces; ++p) {
      points.emplace_back(path[i - 1] +
                          (path[i] - path[i - 1]) * (static_cast<double>(p) / pieces));
    }
  }
  StartState start;
  start.velocity.head<3>() = options.start_velocity;
  start.acceleration.head<3>() = options.start_acceleration;

  TrajectoryResult result;
  for (int round = 0;; ++round) {
    Allocation a = allocate_times(with_yaw(points, options), limits, start, options);
    if (!a.feasible) {
      base.resolves = round;
      return failure(TrajectoryStatus::kInfeasible, a.reason, base, started);
    }
    TrajectoryMetrics metrics = a.check.metrics;
    metrics.path_length_m = base.path_length_m;
    metrics.lower_bound_s = base.lower_bound_s;
    metrics.resolves = round;
    metrics.min_clearance_m = std::numeric_limits<double>::infinity();
    if (field != nullptr) {
      const ClearanceScan c = scan_clearance(
          a.trajectory, *field, options.clearance_radius_m, options.clearance_check_spacing_m,
          metrics.max_speed_m_s * 1.05, std::max(metrics.max_acceleration_m_s2 * 1.05, 1e-3));
      metrics.min_clearance_m = c.min_clearance;
      if (!c.violations.empty()) {
        if (round >= options.max_resolves) {
          metrics.duration_s = 0.0;
          return failure(TrajectoryStatus::kClearanceFailed,
                         "the trajectory still comes within " + std::to_string(c.min_clearance) +
                             " m of an obstacle (radius " +
                             std::to_string(options.clearance_radius_m) + " m) after " +
                             std::to_string(round) + " re-solves",
                         metrics, started);
        }
        // Pull the curve back onto the path: insert, in each offending piece, the path point
        // nearest the worst violation (kept off the piece's ends so that pieces keep a length).
        for (auto v = c.violations.rbegin(); v != c.violations.rend(); ++v) {
          const std::size_t i = static_cast<std::size_t>(v->segment);
          const Eigen::Vector3d p = a.trajectory.sample(v->time_s).position;
          const Eigen::Vector3d chord = points[i + 1] - points[i];
          const double s = std::clamp((p - points[i]).dot(chord) / chord.squaredNorm(), 0.2, 0.8);
          points.insert(points.begin() + static_cast<std::ptrdiff_t>(i + 1), points[i] + s * chord);
        }
        continue;
      }
    }
    result.status = TrajectoryStatus::kOk;
    result.trajectory = std::move(a.trajectory);
    result.waypoints = points;
    result.metrics = metrics;
    break;
  }
  result.metrics.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return result;
}

Trajectory trapezoid_trajectory(const std::vector<Eigen::Vector3d>& waypoints, double max_speed,
                                double max_acceleration, double yaw_rad) {
  if (!std::isfinite(max_speed) || max_speed <= 0.0 || !std::isfinite(max_acceleration) ||
      max_acceleration <= 0.0) {
    throw Error(ErrorKind::kBadInput, "trapezoid trajectory: limits must be positive");
  }
  if (waypoints.empty()) throw Error(ErrorKind::kBadInput, "trapezoid trajectory: no waypoints");
  for (const auto& w : waypoints) {
    if (!w.allFinite()) throw Error(ErrorKind::kBadInput, "trapezoid trajectory: non-finite point");
  }
  constexpr int kCount = 3;  // quadratic pieces: p0 + v0·T·τ + ½·a·T²·τ²
  std::vector<double> durations;
  std::vector<double> coefficients;
  auto piece = [&](const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& a,
                   double duration) {
    if (duration <= 1e-12) return;
    durations.push_back(duration);
    for (int d = 0; d < 3; ++d) {
      coefficients.push_back(p0[d]);
      coefficients.push_back(v0[d] * duration);
      coefficients.push_back(0.5 * a[d] * duration * duration);
    }
    coefficients.insert(coefficients.end(), {yaw_rad, 0.0, 0.0});
  };
  for (std::size_t i = 1; i < waypoints.size(); ++i) {
    const Eigen::Vector3d& from = waypoints[i - 1];
    const double length = (waypoints[i] - from).norm();
    if (length <= kDuplicateDistance) continue;
    const Eigen::Vector3d u = (waypoints[i] - from) / length;
    const Eigen::Vector3d acc = u * max_acceleration;
    double peak = max_speed;
    double ramp = max_speed / max_acceleration;
    double cruise = (length - max_speed * ramp) / max_speed;
    if (cruise < 0.0) {  // triangular: never reaches max speed
      ramp = std::sqrt(length / max_acceleration);
      peak = max_acceleration * ramp;
      cruise = 0.0;
    }
    const double ramp_length = 0.5 * peak * ramp;
    piece(from, Eigen::Vector3d::Zero(), acc, ramp);
    piece(from + u * ramp_length, u * peak, Eigen::Vector3d::Zero(), cruise);
    piece(waypoints[i] - u * ramp_length, u * peak, -acc, ramp);
  }
  if (durations.empty()) return Trajectory::stationary(waypoints.front(), yaw_rad);
  return Trajectory(kCount, std::move(durations), std::move(coefficients));
}

nlohmann::json to_json(const TrajectoryResult& result) {
  const TrajectoryMetrics& m = result.metrics;
  nlohmann::json out;
  out["status"] = to_string(result.status);
  if (!result.reason.empty()) out["reason"] = result.reason;
  out["duration_s"] = m.duration_s;
  out["max_speed_m_s"] = m.max_speed_m_s;
  out["max_acceleration_m_s2"] = m.max_acceleration_m_s2;
  out["max_thrust_n"] = m.max_thrust_n;
  out["max_tilt_rad"] = m.max_tilt_rad;
  out["max_body_rate_rad_s"] = m.max_body_rate_rad_s;
  // No field, no clearance check: null rather than an unrepresentable infinity.
  out["min_clearance_m"] =
      std::isfinite(m.min_clearance_m) ? nlohmann::json(m.min_clearance_m) : nlohmann::json();
  out["resolves"] = m.resolves;
  out["segments"] = m.segments;
  out["path_length_m"] = m.path_length_m;
  out["lower_bound_s"] = m.lower_bound_s;
  out["solve_ms"] = m.solve_ms;
  return out;
}

}  // namespace mavnav::traj
