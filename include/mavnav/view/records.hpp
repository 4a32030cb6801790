// Inputs of the viewer and the flight plot, read from the files the other commands write: the plan
// JSON of `mavnav plan --json`, the trajectory set-point CSV of `mavnav plan --traj-out` and the
// flight log CSV of `mavnav fly --log`. Readers go by column name, so extra columns are ignored and
// a missing optional column is reported through the `has_*` flags instead of as an error. All
// positions are in the `world` frame (metres, z up), times in seconds, angular rates in rad/s.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace mavnav::view {

// A display label and its already formatted value, shown as one line of the metrics panel.
using Metric = std::pair<std::string, std::string>;

struct PlanRecord {
  std::string status;
  std::vector<Eigen::Vector3d> waypoints;
  double radius_m = 0.0;  // 0 when the plan does not state it
  std::vector<Metric> metrics;
};

struct TrajectorySample {
  double t = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  double yaw = 0.0;
};

struct FlightLogRow {
  double t = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // body → world
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d estimate = Eigen::Vector3d::Zero();
  Eigen::Vector3d setpoint = Eigen::Vector3d::Zero();
  std::array<double, 6> rotor_speeds_rad_s{};
  int waypoint = -1;
};

struct FlightLog {
  std::vector<FlightLogRow> rows;
  bool has_attitude = false;
  bool has_velocity = false;
  bool has_estimate = false;
  bool has_setpoint = false;
  bool has_rotor_speeds = false;
};

// Parsers throw mavnav::Error(kBadInput) naming `source` and the line on a missing required column
// (t,x,y,z), a non-numeric or non-finite cell, or times that go backwards; kIo when a file cannot
// be opened. The row count is bounded by `max_rows` (kResourceLimit beyond it).
inline constexpr std::size_t kDefaultMaxRows = 5'000'000;
PlanRecord read_plan_json(std::istream& in, const std::string& source);
std::vector<TrajectorySample> read_trajectory_csv(std::istream& in, const std::string& source,
                                                  std::size_t max_rows = kDefaultMaxRows);
FlightLog read_flight_log_csv(std::istream& in, const std::string& source,
                              std::size_t max_rows = kDefaultMaxRows);
PlanRecord load_plan_json(const std::filesystem::path& path);
std::vector<TrajectorySample> load_trajectory_csv(const std::filesystem::path& path);
FlightLog load_flight_log_csv(const std::filesystem::path& path);

// Electrical-free mechanical rotor power: each rotor turns against its drag torque k_m·k_f·ω², so
// it draws k_f·k_m·|ω|³ watts. Firefly coefficients by default.
struct RotorPowerModel {
  double thrust_coefficient = 8.54858e-6;  // N·s²
  double moment_coefficient = 0.016;       // m
};

// Energy (J) spent by the rotors from the first row up to each row: left Riemann sum of the power
// over the logged steps, so element 0 is 0 and the vector has one entry per row.
std::vector<double> cumulative_rotor_energy(const FlightLog& log,
                                            const RotorPowerModel& model = {});

struct FlightSummary {
  double duration_s = 0.0;
  double track_length_m = 0.0;
  double max_speed_m_s = 0.0;
  double max_position_error_m = 0.0;  // |position − setpoint|, when the log has set-points
  double rms_position_error_m = 0.0;
  double final_position_error_m = 0.0;
  double max_estimate_error_m = 0.0;  // |estimate − position|, when the log has estimates
  double energy_j = 0.0;
};
FlightSummary summarize_flight(const FlightLog& log, const RotorPowerModel& model = {});

}  // namespace mavnav::view
