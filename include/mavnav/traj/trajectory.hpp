// Trajectories: what the position controller tracks, as a function of time.
//
// A Trajectory is a piecewise polynomial in the `world` frame (metres, seconds, radians, z up):
// for each segment, one polynomial per axis x, y, z and one for yaw, all of the same number of
// coefficients. Each segment is stored in normalised time τ = (t − t_start) / T ∈ [0, 1], which
// keeps the coefficients O(position) whatever the duration and lets sample() evaluate high-order
// pieces without cancellation. sample(t) is allocation-free and O(log segments), so a simulator
// can call it at every control step. Before 0 and after duration() the trajectory holds its end
// states (time is clamped), so a stationary "trajectory" of one point is simply zero segments.
//
// The writers produce what a controller consumes: setpoints at a fixed rate (CSV or JSON) and the
// polynomial coefficients (JSON, in real local time t − t_start, ascending powers).
#pragma once

#include <Eigen/Core>
#include <iosfwd>
#include <nlohmann/json_fwd.hpp>
#include <vector>

namespace mavnav::traj {

// The flat outputs and their derivatives at one instant (world frame).
struct TrajectorySample {
  double time_s = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  Eigen::Vector3d jerk = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
};

// Index of the flat-output dimension in a segment's coefficient block.
enum class Axis : int { kX = 0, kY = 1, kZ = 2, kYaw = 3 };
inline constexpr int kDimensions = 4;
inline constexpr int kMaxCoefficients = 16;

class Trajectory {
 public:
  // Zero segments, holding the origin with yaw 0.
  Trajectory() = default;

  // `durations` (s, each > 0) and `normalised_coefficients`, laid out segment-major, then dimension
  // (x, y, z, yaw), then ascending power of τ: coefficient m of dimension d of segment i is at
  // (i·4 + d)·coefficient_count + m. Throws mavnav::Error on inconsistent sizes, a count outside
  // [1, kMaxCoefficients], non-positive or non-finite durations, or non-finite coefficients.
  Trajectory(int coefficient_count, std::vector<double> durations,
             std::vector<double> normalised_coefficients);

  // Hovering at `position` with `yaw_rad`: zero segments, duration 0.
  static Trajectory stationary(const Eigen::Vector3d& position, double yaw_rad);

  [[nodiscard]] double duration() const { return starts_.empty() ? 0.0 : end_time_; }
  [[nodiscard]] int segment_count() const { return static_cast<int>(durations_.size()); }
  [[nodiscard]] int coefficient_count() const { return coefficient_count_; }
  [[nodiscard]] bool empty() const { return durations_.empty(); }
  [[nodiscard]] double segment_duration(int segment) const { return durations_.at(segment); }
  [[nodiscard]] double segment_start(int segment) const { return starts_.at(segment); }
  [[nodiscard]] const std::vector<double>& segment_durations() const { return durations_; }

  // The segment covering time t (clamped into [0, duration()]); 0 when there are no segments.
  [[nodiscard]] int segment_at(double t) const;

  // Position, velocity, acceleration, jerk and yaw at time t (clamped into [0, duration()]).
  [[nodiscard]] TrajectorySample sample(double t) const;

  // Coefficients of `dimension` on `segment` in real local time s = t − segment_start(segment):
  // value(s) = Σ_m c_m·s^m.
  [[nodiscard]] Eigen::VectorXd local_time_coefficients(int segment, Axis dimension) const;
  [[nodiscard]] const std::vector<double>& normalised_coefficients() const { return coefficients_; }

 private:
  int coefficient_count_ = 1;
  std::vector<double> durations_;
  std::vector<double> starts_;
  double end_time_ = 0.0;
  // Used when there are no segments.
  Eigen::Vector3d hold_position_ = Eigen::Vector3d::Zero();
  double hold_yaw_ = 0.0;
  std::vector<double> coefficients_;
};

// Setpoints at `rate_hz` from t = 0, plus one at duration() if the grid misses it, as CSV with the
// header `t,x,y,z,vx,vy,vz,ax,ay,az,yaw`. Throws mavnav::Error on a non-positive rate, on more
// than `max_rows` rows, or when the stream fails.
void write_setpoints_csv(std::ostream& out, const Trajectory& trajectory, double rate_hz,
                         long max_rows = 10'000'000);

// The same setpoints as JSON: {"rate_hz", "columns": [...], "rows": [[t, x, ...], ...]}.
nlohmann::json setpoints_json(const Trajectory& trajectory, double rate_hz,
                              long max_rows = 1'000'000);

// The polynomial coefficients: {"duration_s", "coefficient_count", "time_basis":
// "local_seconds_ascending", "segments": [{"start_s", "duration_s", "x": [...], "y", "z",
// "yaw"}]}. Empty trajectories add "hold": {"position", "yaw"}.
nlohmann::json to_json(const Trajectory& trajectory);

}  // namespace mavnav::traj
