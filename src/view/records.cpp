#include "mavnav/view/records.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unordered_map>

#include "mavnav/core/error.hpp"
#include "mavnav/core/text.hpp"

namespace mavnav::view {
namespace {

[[noreturn]] void bad_input(const std::string& source, std::size_t line, const std::string& what) {
  throw Error(ErrorKind::kBadInput,
              source + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what);
}

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    cells.push_back(
        line.substr(begin, comma == std::string_view::npos ? line.size() - begin : comma - begin));
    if (comma == std::string_view::npos) break;
    begin = comma + 1;
  }
  for (auto& cell : cells) {
    while (!cell.empty() && (cell.front() == ' ' || cell.front() == '\t')) cell.remove_prefix(1);
    while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\t' || cell.back() == '\r'))
      cell.remove_suffix(1);
  }
  return cells;
}

// A CSV table read column by column name; rows are parsed lazily into doubles.
class CsvTable {
 public:
  CsvTable(std::istream& in, std::string source, std::size_t max_rows)
      : in_(in), source_(std::move(source)), max_rows_(max_rows) {
    std::string header;
    while (std::getline(in_, header)) {
      ++line_;
      if (!split_commas(header).front().empty()) break;
    }
    if (header.empty()) bad_input(source_, 0, "empty file, expected a CSV header");
    const auto names = split_commas(header);
    for (std::size_t i = 0; i < names.size(); ++i) columns_[std::string(names[i])] = i;
    width_ = names.size();
    values_.resize(width_);
  }

  [[nodiscard]] int column(const std::string& name) const {
    const auto it = columns_.find(name);
    return it == columns_.end() ? -1 : static_cast<int>(it->second);
  }
  [[nodiscard]] int required(const std::string& name) const {
    const int c = column(name);
    if (c < 0) bad_input(source_, 1, "missing column '" + name + "'");
    return c;
  }
  [[nodiscard]] bool has_all(std::initializer_list<const char*> names) const {
    for (const char* n : names)
      if (column(n) < 0) return false;
    return true;
  }

  // Advances to the next data row; false at the end of the file.
  bool next() {
    std::string text;
    while (std::getline(in_, text)) {
      ++line_;
      if (text.empty() || text == "\r") continue;
      if (++rows_ > max_rows_) {
        throw Error(ErrorKind::kResourceLimit,
                    source_ + ": more than " + std::to_string(max_rows_) + " rows");
      }
      const auto cells = split_commas(text);
      if (cells.size() != width_) {
        bad_input(
            source_, line_,
            "expected " + std::to_string(width_) + " cells, found " + std::to_string(cells.size()));
      }
      for (std::size_t i = 0; i < width_; ++i) {
        double v = 0.0;
        const auto [end, error] =
            std::from_chars(cells[i].data(), cells[i].data() + cells[i].size(), v);
        if (error != std::errc() || end != cells[i].data() + cells[i].size() || !std::isfinite(v)) {
          bad_input(source_, line_,
                    "cell " + std::to_string(i + 1) + " ('" + std::string(cells[i]) +
                        "') is not a finite number");
        }
        values_[i] = v;
      }
      return true;
    }
    return false;
  }
  [[nodiscard]] double at(int column) const { return values_[static_cast<std::size_t>(column)]; }
  [[nodiscard]] Eigen::Vector3d vec(int cx, int cy, int cz) const {
    return {at(cx), at(cy), at(cz)};
  }
  [[nodiscard]] std::size_t line() const { return line_; }
  [[nodiscard]] const std::string& source() const { return source_; }

 private:
  std::istream& in_;
  std::string source_;
  std::size_t max_rows_;
  std::size_t line_ = 0;
  std::size_t rows_ = 0;
  std::size_t width_ = 0;
  std::unordered_map<std::string, std::size_t> columns_;
  std::vector<double> values_;
};

void check_time_order(const CsvTable& table, double previous, double t, bool first) {
  if (!first && t < previous) {
    bad_input(
        table.source(), table.line(),
        "time goes backwards (" + std::to_string(t) + " after " + std::to_string(previous) + ")");
  }
}

std::ifstream open_input(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::kIo, path.string() + ": cannot open for reading");
  return in;
}

}  // namespace

PlanRecord read_plan_json(std::istream& in, const std::string& source) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    bad_input(source, 0, std::string("not valid JSON: ") + e.what());
  }
  if (!doc.is_object()) bad_input(source, 0, "expected a JSON object (the output of mavnav plan)");
  PlanRecord plan;
  if (doc.contains("status") && doc["status"].is_string()) plan.status = doc["status"];
  if (!doc.contains("waypoints") || !doc["waypoints"].is_array())
    bad_input(source, 0, "missing array 'waypoints'");
  for (const auto& point : doc["waypoints"]) {
    if (!point.is_array() || point.size() != 3 || !point[0].is_number() || !point[1].is_number() ||
        !point[2].is_number())
      bad_input(source, 0, "each waypoint must be [x, y, z]");
    const Eigen::Vector3d p(point[0].get<double>(), point[1].get<double>(), point[2].get<double>());
    if (!p.allFinite()) bad_input(source, 0, "non-finite waypoint");
    plan.waypoints.push_back(p);
  }
  if (doc.contains("radius_m") && doc["radius_m"].is_number()) {
    plan.radius_m = doc["radius_m"].get<double>();
    if (!std::isfinite(plan.radius_m) || plan.radius_m < 0)
      bad_input(source, 0, "radius_m must be a non-negative number");
  }
  const auto add = [&](const char* label, const nlohmann::json& value, int decimals,
                       const char* unit) {
    if (value.is_number()) plan.metrics.emplace_back(label, format_number(value, decimals, unit));
  };
  if (!plan.status.empty()) plan.metrics.emplace_back("plan status", plan.status);
  if (doc.contains("planner") && doc["planner"].is_string())
    plan.metrics.emplace_back("planner", doc["planner"].get<std::string>());
  add("path length", doc.value("length_m", nlohmann::json()), 2, " m");
  add("min clearance", doc.value("min_clearance_m", nlohmann::json()), 3, " m");
  add("safety radius", doc.value("radius_m", nlohmann::json()), 2, " m");
  plan.metrics.emplace_back("waypoints", std::to_string(plan.waypoints.size()));
  if (doc.contains("stats") && doc["stats"].is_object())
    add("plan time", doc["stats"].value("plan_ms", nlohmann::json()), 1, " ms");
  return plan;
}

std::vector<TrajectorySample> read_trajectory_csv(std::istream& in, const std::string& source,
                                                  std::size_t max_rows) {
  CsvTable table(in, source, max_rows);
  const int ct = table.required("t"), cx = table.required("x"), cy = table.required("y"),
            cz = table.required("z");
  const bool has_v = table.has_all({"vx", "vy", "vz"});
  const bool has_a = table.has_all({"ax", "ay", "az"});
  const int cyaw = table.column("yaw");
  std::vector<TrajectorySample> samples;
  while (table.next()) {
    TrajectorySample s;
    s.t = table.at(ct);
    check_time_order(table, samples.empty() ? 0.0 : samples.back().t, s.t, samples.empty());
    s.position = table.vec(cx, cy, cz);
    if (has_v) s.velocity = table.vec(table.column("vx"), table.column("vy"), table.column("vz"));
    if (has_a)
      s.acceleration = table.vec(table.column("ax"), table.column("ay"), table.column("az"));
    if (cyaw >= 0) s.yaw = table.at(cyaw);
    samples.push_back(s);
  }
  return samples;
}

FlightLog read_flight_log_csv(std::istream& in, const std::string& source, std::size_t max_rows) {
  CsvTable table(in, source, max_rows);
  const int ct = table.required("t"), cx = table.required("x"), cy = table.required("y"),
            cz = table.required("z");
  FlightLog log;
  log.has_attitude = table.has_all({"qw", "qx", "qy", "qz"});
  log.has_velocity = table.has_all({"vx", "vy", "vz"});
  log.has_estimate = table.has_all({"est_x", "est_y", "est_z"});
  log.has_setpoint = table.has_all({"sp_x", "sp_y", "sp_z"});
  log.has_rotor_speeds = table.has_all({"w1", "w2", "w3", "w4", "w5", "w6"});
  const int cwp = table.column("wp");
  std::array<int, 6> rotor_columns{};
  static constexpr std::array<const char*, 6> kRotorColumns = {"w1", "w2", "w3", "w4", "w5", "w6"};
  for (int i = 0; i < 6; ++i) rotor_columns[i] = table.column(kRotorColumns[i]);
  while (table.next()) {
    FlightLogRow row;
    row.t = table.at(ct);
    check_time_order(table, log.rows.empty() ? 0.0 : log.rows.back().t, row.t, log.rows.empty());
    row.position = table.vec(cx, cy, cz);
    if (log.has_attitude) {
      row.attitude = Eigen::Quaterniond(table.at(table.column("qw")), table.at(table.column("qx")),
                                        table.at(table.column("qy")), table.at(table.column("qz")));
      if (row.attitude.norm() < 1e-9) bad_input(source, table.line(), "zero attitude quaternion");
      row.attitude.normalize();
    }
    if (log.has_velocity)
      row.velocity = table.vec(table.column("vx"), table.column("vy"), table.column("vz"));
    if (log.has_estimate)
      row.estimate = table.vec(table.column("est_x"), table.column("est_y"), table.column("est_z"));
    if (log.has_setpoint)
      row.setpoint = table.vec(table.column("sp_x"), table.column("sp_y"), table.column("sp_z"));
    if (log.has_rotor_speeds)
      for (int i = 0; i < 6; ++i) row.rotor_speeds_rad_s[i] = table.at(rotor_columns[i]);
    if (cwp >= 0) row.waypoint = static_cast<int>(table.at(cwp));
    log.rows.push_back(row);
  }
  return log;
}

PlanRecord load_plan_json(const std::filesystem::path& path) {
  auto in = open_input(path);
  return read_plan_json(in, path.string());
}
std::vector<TrajectorySample> load_trajectory_csv(const std::filesystem::path& path) {
  auto in = open_input(path);
  return read_trajectory_csv(in, path.string());
}
FlightLog load_flight_log_csv(const std::filesystem::path& path) {
  auto in = open_input(path);
  return read_flight_log_csv(in, path.string());
}

std::vector<double> cumulative_rotor_energy(const FlightLog& log, const RotorPowerModel& model) {
  std::vector<double> energy(log.rows.size(), 0.0);
  if (!log.has_rotor_speeds) return energy;
  const double k = model.thrust_coefficient * model.moment_coefficient;
  for (std::size_t i = 1; i < log.rows.size(); ++i) {
    double power = 0.0;
    for (const double w : log.rows[i - 1].rotor_speeds_rad_s) power += std::abs(w * w * w);
    energy[i] = energy[i - 1] + k * power * (log.rows[i].t - log.rows[i - 1].t);
  }
  return energy;
}

FlightSummary summarize_flight(const FlightLog& log, const RotorPowerModel& model) {
  FlightSummary s;
  if (log.rows.empty()) return s;
  s.duration_s = log.rows.back().t - log.rows.front().t;
  double squared_error_sum = 0.0;
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const FlightLogRow& row = log.rows[i];
    if (i > 0) {
      const FlightLogRow& prev = log.rows[i - 1];
      s.track_length_m += (row.position - prev.position).norm();
      if (!log.has_velocity && row.t > prev.t) {
        s.max_speed_m_s =
            std::max(s.max_speed_m_s, (row.position - prev.position).norm() / (row.t - prev.t));
      }
    }
    if (log.has_velocity) s.max_speed_m_s = std::max(s.max_speed_m_s, row.velocity.norm());
    if (log.has_setpoint) {
      const double e = (row.position - row.setpoint).norm();
      s.max_position_error_m = std::max(s.max_position_error_m, e);
      squared_error_sum += e * e;
      s.final_position_error_m = e;
    }
    if (log.has_estimate) {
      s.max_estimate_error_m =
          std::max(s.max_estimate_error_m, (row.estimate - row.position).norm());
    }
  }
  if (log.has_setpoint)
    s.rms_position_error_m = std::sqrt(squared_error_sum / double(log.rows.size()));
  s.energy_j = cumulative_rotor_energy(log, model).back();
  return s;
}

}  // namespace mavnav::view
