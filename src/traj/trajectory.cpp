#include "mavnav/traj/trajectory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "mavnav/core/error.hpp"

namespace mavnav::traj {
namespace {

// Value and first three τ-derivatives of Σ c_m τ^m, by a Horner scheme carried for each order.
std::array<double, 4> evaluate(const double* c, int count, double tau) {
  double p0 = 0.0, p1 = 0.0, p2 = 0.0, p3 = 0.0;
  for (int m = count - 1; m >= 0; --m) {
    p3 = p3 * tau + p2;
    p2 = p2 * tau + p1;
    p1 = p1 * tau + p0;
    p0 = p0 * tau + c[m];
  }
  // The recursion builds p^(j)/j!; undo the factorials.
  return {p0, p1, 2.0 * p2, 6.0 * p3};
}

long setpoint_count(const Trajectory& trajectory, double rate_hz, long max_rows) {
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0) {
    throw Error(ErrorKind::kBadInput, "setpoint rate must be a positive number of Hz");
  }
  const double steps = std::floor(trajectory.duration() * rate_hz + 1e-9);
  if (steps + 2.0 > static_cast<double>(max_rows)) {
    throw Error(ErrorKind::kResourceLimit, "setpoints: " + std::to_string(trajectory.duration()) +
                                               " s at " + std::to_string(rate_hz) +
                                               " Hz exceed the limit of " +
                                               std::to_string(max_rows) + " rows");
  }
  return static_cast<long>(steps) + 1;
}

// Times of the setpoints: k / rate (no accumulated rounding) and the end if the grid misses it.
template <typename Row>
void for_each_setpoint(const Trajectory& trajectory, double rate_hz, long max_rows, Row&& row) {
  const long count = setpoint_count(trajectory, rate_hz, max_rows);
  double last = 0.0;
  for (long k = 0; k < count; ++k) {
    last = static_cast<double>(k) / rate_hz;
    row(trajectory.sample(last));
  }
  if (trajectory.duration() - last > 1e-9) row(trajectory.sample(trajectory.duration()));
}

}  // namespace

Trajectory::Trajectory(int coefficient_count, std::vector<double> durations,
                       std::vector<double> normalised_coefficients)
    : coefficient_count_(coefficient_count),
      durations_(std::move(durations)),
      coefficients_(std::move(normalised_coefficients)) {
  if (coefficient_count_ < 1 || coefficient_count_ > kMaxCoefficients) {
    throw Error(ErrorKind::kBadInput, "trajectory: coefficient count " +
                                          std::to_string(coefficient_count_) + " outside [1, " +
                                          std::to_string(kMaxCoefficients) + "]");
  }
  const std::size_t expected =
      durations_.size() * static_cast<std::size_t>(kDimensions * coefficient_count_);
  if (coefficients_.size() != expected) {
    throw Error(ErrorKind::kBadInput, "trajectory: " + std::to_string(coefficients_.size()) +
                                          " coefficients for " + std::to_string(durations_.size()) +
                                          " segments, expected " + std::to_string(expected));
  }
  starts_.reserve(durations_.size());
  double t = 0.0;
  for (std::size_t i = 0; i < durations_.size(); ++i) {
    if (!std::isfinite(durations_[i]) || durations_[i] <= 0.0) {
      throw Error(ErrorKind::kBadInput,
                  "trajectory: segment " + std::to_string(i) + " has a non-positive duration");
    }
    starts_.push_back(t);
    t += durations_[i];
  }
  end_time_ = t;
  for (const double c : coefficients_) {
    if (!std::isfinite(c)) throw Error(ErrorKind::kBadInput, "trajectory: non-finite coefficient");
  }
}

Trajectory Trajectory::stationary(const Eigen::Vector3d& position, double yaw_rad) {
  if (!position.allFinite() || !std::isfinite(yaw_rad)) {
    throw Error(ErrorKind::kBadInput, "trajectory: non-finite hover point");
  }
  Trajectory t;
  t.hold_position_ = position;
  t.hold_yaw_ = yaw_rad;
  return t;
}

int Trajectory::segment_at(double t) const {
  if (starts_.size() <= 1) return 0;
  // The last segment whose start is ≤ t.
  const auto it = std::upper_bound(starts_.begin() + 1, starts_.end(), t);
  return static_cast<int>(it - starts_.begin()) - 1;
}

TrajectorySample Trajectory::sample(double t) const {
  TrajectorySample s;
  s.time_s = t;
  if (durations_.empty()) {
    s.position = hold_position_;
    s.yaw_rad = hold_yaw_;
    return s;
  }
  const double clamped = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, end_time_);
  const int i = segment_at(clamped);
  const double duration = durations_[i];
  const double tau = std::clamp((clamped - starts_[i]) / duration, 0.0, 1.0);
  const double inv = 1.0 / duration;
  const double inv2 = inv * inv;
  const double inv3 = inv2 * inv;
  const double* block = coefficients_.data() + static_cast<std::size_t>(i) * kDimensions *
                                                   static_cast<std::size_t>(coefficient_count_);
  for (int d = 0; d < 3; ++d) {
    const auto v = evaluate(block + d * coefficient_count_, coefficient_count_, tau);
    s.position[d] = v[0];
    s.velocity[d] = v[1] * inv;
    s.acceleration[d] = v[2] * inv2;
    s.jerk[d] = v[3] * inv3;
  }
  const auto yaw = evaluate(block + 3 * coefficient_count_, coefficient_count_, tau);
  s.yaw_rad = yaw[0];
  s.yaw_rate_rad_s = yaw[1] * inv;
  return s;
}

Eigen::VectorXd Trajectory::local_time_coefficients(int segment, Axis dimension) const {
  if (segment < 0 || segment >= segment_count()) {
    throw Error(ErrorKind::kBadInput, "trajectory: no segment " + std::to_string(segment));
  }
  const double* c = coefficients_.data() + (static_cast<std::size_t>(segment) * kDimensions +
                                            static_cast<std::size_t>(dimension)) *
                                               static_cast<std::size_t>(coefficient_count_);
  Eigen::VectorXd out(coefficient_count_);
  double scale = 1.0;
  for (int m = 0; m < coefficient_count_; ++m) {
    out[m] = c[m] * scale;
    scale /= durations_[segment];
  }
  return out;
}

void write_setpoints_csv(std::ostream& out, const Trajectory& trajectory, double rate_hz,
                         long max_rows) {
  out << "t,x,y,z,vx,vy,vz,ax,ay,az,yaw\n";
  char line[512];
  for_each_setpoint(trajectory, rate_hz, max_rows, [&](const TrajectorySample& s) {
    std::snprintf(line, sizeof line, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                  s.time_s, s.position.x(), s.position.y(), s.position.z(), s.velocity.x(),
                  s.velocity.y(), s.velocity.z(), s.acceleration.x(), s.acceleration.y(),
                  s.acceleration.z(), s.yaw_rad);
    out << line;
  });
  if (!out) throw Error(ErrorKind::kIo, "setpoints: writing the CSV stream failed");
}

nlohmann::json setpoints_json(const Trajectory& trajectory, double rate_hz, long max_rows) {
  nlohmann::json rows = nlohmann::json::array();
  for_each_setpoint(trajectory, rate_hz, max_rows, [&](const TrajectorySample& s) {
    rows.push_back({s.time_s, s.position.x(), s.position.y(), s.position.z(), s.velocity.x(),
                    s.velocity.y(), s.velocity.z(), s.acceleration.x(), s.acceleration.y(),
                    s.acceleration.z(), s.yaw_rad});
  });
  return {{"rate_hz", rate_hz},
          {"columns", {"t", "x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az", "yaw"}},
          {"rows", std::move(rows)}};
}

nlohmann::json to_json(const Trajectory& trajectory) {
  nlohmann::json out;
  out["duration_s"] = trajectory.duration();
  out["coefficient_count"] = trajectory.coefficient_count();
  out["time_basis"] = "local_seconds_ascending";
  nlohmann::json segments = nlohmann::json::array();
  static constexpr std::array<const char*, kDimensions> kNames = {"x", "y", "z", "yaw"};
  for (int i = 0; i < trajectory.segment_count(); ++i) {
    nlohmann::json seg;
    seg["start_s"] = trajectory.segment_start(i);
    seg["duration_s"] = trajectory.segment_duration(i);
    for (int d = 0; d < kDimensions; ++d) {
      const Eigen::VectorXd c = trajectory.local_time_coefficients(i, static_cast<Axis>(d));
      seg[kNames[d]] = std::vector<double>(c.data(), c.data() + c.size());
    }
    segments.push_back(std::move(seg));
  }
  out["segments"] = std::move(segments);
  if (trajectory.empty()) {
    const TrajectorySample s = trajectory.sample(0.0);
    out["hold"] = {{"position", {s.position.x(), s.position.y(), s.position.z()}},
                   {"yaw", s.yaw_rad}};
  }
  return out;
}

}  // namespace mavnav::traj
