// Mission files: one's own waypoint lists as YAML, read strictly into a sim::Mission.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "mavnav/core/error.hpp"
#include "mavnav/sim/mission.hpp"
#include "mavnav/sim/sensors.hpp"

namespace mavnav::sim {
namespace {

// Every message names the file and the key path ("waypoints[2].position").
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw Error(ErrorKind::kBadInput, file_ + ": " + key + ": " + problem);
  }

  void only_keys(const YAML::Node& node, const std::string& key,
                 const std::set<std::string>& allowed) const {
    if (!node.IsMap()) fail(key, "expected a mapping");
    for (const auto& item : node) {
      if (!item.first.IsScalar()) {
        fail(key.empty() ? "(top level)" : key,
             "a key must be a plain name, not a list or mapping");
      }
      const std::string name = item.first.Scalar();
      if (!allowed.contains(name)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(key.empty() ? name : key + "." + name, "unknown key (expected one of " + list + ")");
      }
    }
  }

  [[nodiscard]] double number(const YAML::Node& node, const std::string& key,
                              bool allow_infinity = false) const {
    if (!node.IsScalar()) fail(key, "expected a number");
    double v = 0.0;
    try {
      v = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "expected a number, got '" + node.Scalar() + "'");
    }
    if (std::isnan(v) || (!allow_infinity && std::isinf(v))) fail(key, "must be a finite number");
    return v;
  }

  [[nodiscard]] double at_least(const YAML::Node& node, const std::string& key, double low,
                                bool strictly) const {
    const double v = number(node, key);
    if (strictly ? !(v > low) : !(v >= low)) {
      std::ostringstream s;
      s << "must be " << (strictly ? "> " : "≥ ") << low << ", got " << v;
      fail(key, s.str());
    }
    return v;
  }

  // A number in [low, high] (or (low, high] when `strictly`): the sane range of a key.
  [[nodiscard]] double within(const YAML::Node& node, const std::string& key, double low,
                              double high, bool strictly) const {
    const double v = at_least(node, key, low, strictly);
    if (v > high) {
      std::ostringstream s;
      s << "must be at most " << high << ", got " << v;
      fail(key, s.str());
    }
    return v;
  }

  [[nodiscard]] bool boolean(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(key, "expected true or false");
    try {
      return node.as<bool>();
    } catch (const YAML::Exception&) {
      fail(key, "expected true or false, got '" + node.Scalar() + "'");
    }
  }

  [[nodiscard]] std::string text(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(key, "expected a string");
    return node.Scalar();
  }

  // A point with every coordinate within ±`bound` (metres, or m/s for a wind).
  [[nodiscard]] Eigen::Vector3d point(const YAML::Node& node, const std::string& key,
                                      double bound = kMaxCoordinate) const {
    if (!node.IsSequence() || node.size() != 3) fail(key, "expected [x, y, z]");
    Eigen::Vector3d p;
    for (int i = 0; i < 3; ++i) {
      const std::string at = key + "[" + std::to_string(i) + "]";
      p[i] = number(node[i], at);
      if (std::abs(p[i]) > bound) {
        std::ostringstream s;
        s << "must lie within ±" << bound << ", got " << p[i];
        fail(at, s.str());
      }
    }
    return p;
  }

  // Missions are flown in maps of at most a few kilometres.
  static constexpr double kMaxCoordinate = 1e4;

  [[nodiscard]] YAML::Node sequence(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence()) fail(key, "expected a list");
    return node;
  }

 private:
  std::string file_;
};

FailureKind failure_kind(const Reader& r, const std::string& name, const std::string& key) {
  if (name == "dropout") return FailureKind::kDropout;
  if (name == "frozen") return FailureKind::kFrozen;
  if (name == "growing_bias") return FailureKind::kGrowingBias;
  if (name == "noise_burst") return FailureKind::kNoiseBurst;
  r.fail(key, "unknown failure '" + name + "' (expected dropout, frozen, growing_bias or " +
                  "noise_burst)");
}

PoseSensorParams pose_sensor(const Reader& r, const YAML::Node& node, const std::string& key) {
  r.only_keys(node, key,
              {"rate_hz", "delay_s", "sigma_position_m", "sigma_attitude_rad", "failures"});
  PoseSensorParams p;
  if (node["rate_hz"]) p.rate_hz = r.within(node["rate_hz"], key + ".rate_hz", 0.0, 1e4, true);
  if (node["delay_s"]) {
    // The sensor buffers kMaxPending samples: the delay may span kMaxPending - 1 periods.
    const double max_delay_s = (PoseSensor::kMaxPending - 1) / p.rate_hz;
    p.delay_s = r.at_least(node["delay_s"], key + ".delay_s", 0.0, false);
    if (p.delay_s > max_delay_s) {
      std::ostringstream s;
      s << "must be at most " << PoseSensor::kMaxPending - 1 << " sample periods (" << max_delay_s
        << " s at rate_hz " << p.rate_hz << "), got " << p.delay_s;
      r.fail(key + ".delay_s", s.str());
    }
  }
  if (node["sigma_position_m"]) {
    p.sigma_position_m =
        r.within(node["sigma_position_m"], key + ".sigma_position_m", 0, 100, false);
  }
  if (node["sigma_attitude_rad"]) {
    p.sigma_attitude_rad =
        r.within(node["sigma_attitude_rad"], key + ".sigma_attitude_rad", 0, 10, false);
  }
  if (node["failures"]) {
    const YAML::Node list = r.sequence(node["failures"], key + ".failures");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string fk = key + ".failures[" + std::to_string(i) + "]";
      const YAML::Node& f = list[i];
      r.only_keys(f, fk, {"kind", "start_s", "end_s", "magnitude"});
      if (!f["kind"]) r.fail(fk + ".kind", "missing");
      if (!f["start_s"]) r.fail(fk + ".start_s", "missing");
      SensorFailure failure;
      failure.kind = failure_kind(r, r.text(f["kind"], fk + ".kind"), fk + ".kind");
      failure.start_s = r.within(f["start_s"], fk + ".start_s", 0.0, 1e5, false);
      if (f["end_s"]) {
        failure.end_s = r.number(f["end_s"], fk + ".end_s", true);
        if (!(failure.end_s > failure.start_s)) r.fail(fk + ".end_s", "must be after start_s");
      }
      if (f["magnitude"])
        failure.magnitude = r.within(f["magnitude"], fk + ".magnitude", 0, 1e3, false);
      p.failures.push_back(failure);
    }
  }
  return p;
}

Mission read_mission(const Reader& r, const YAML::Node& root, const std::filesystem::path& path);

}  // namespace

Mission load_mission(const std::filesystem::path& path) {
  const std::string file = path.string();
  if (!std::filesystem::is_regular_file(path)) {
    throw Error(ErrorKind::kIo, file + ": cannot open mission file");
  }
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::kIo, file + ": cannot open mission file");
  return read_mission(in, path);
}

Mission read_mission(std::istream& in, const std::filesystem::path& path) {
  const std::string file = path.string();
  YAML::Node root;
  try {
    root = YAML::Load(in);
  } catch (const YAML::Exception& e) {
    throw Error(ErrorKind::kBadInput, file + ": not valid YAML: " + e.what());
  }
  const Reader r(file);
  try {
    return read_mission(r, root, path);
  } catch (const YAML::Exception& e) {  // anything the reader's checks did not anticipate
    throw Error(ErrorKind::kBadInput, file + ": " + e.what());
  }
}

namespace {

Mission read_mission(const Reader& r, const YAML::Node& root, const std::filesystem::path& path) {
  const std::string file = path.string();
  if (!root || !root.IsMap()) {
    throw Error(ErrorKind::kBadInput, file + ": expected a mapping with start and waypoints");
  }
  r.only_keys(root, "",
              {"name", "map", "start", "start_on_ground", "settle_s", "takeoff_height_m",
               "waypoints", "pose_sensors", "wind", "prior_map"});
  Mission m;
  m.name = root["name"] ? r.text(root["name"], "name") : path.stem().string();
  if (root["map"]) {
    const std::filesystem::path map = r.text(root["map"], "map");
    if (map.empty()) r.fail("map", "must name a file (leave the key out for an empty world)");
    m.map_path = map.is_absolute() ? map : std::filesystem::absolute(path).parent_path() / map;
  }
  if (root["prior_map"]) {
    const std::string prior = r.text(root["prior_map"], "prior_map");
    if (prior != "none" && prior != "full") {
      r.fail("prior_map", "expected none or full, got '" + prior + "'");
    }
    m.prior_map = prior == "full";
  }
  if (!root["start"]) r.fail("start", "missing");
  m.start_position = r.point(root["start"], "start");
  if (root["start_on_ground"])
    m.start_on_ground = r.boolean(root["start_on_ground"], "start_on_ground");
  if (!m.start_on_ground && !(m.start_position.z() > 0.0)) {
    r.fail("start", "a hovering start must lie above the ground plane z = 0");
  }
  if (root["settle_s"]) m.settle_s = r.within(root["settle_s"], "settle_s", 0.0, 1e5, false);
  if (root["takeoff_height_m"]) {
    // The climb is flown before the mission's clock: bounded so that it ends.
    m.takeoff_height_m = r.within(root["takeoff_height_m"], "takeoff_height_m", 0.0, 100.0, false);
  }
  if (!root["waypoints"]) r.fail("waypoints", "missing");
  const YAML::Node waypoints = r.sequence(root["waypoints"], "waypoints");
  if (waypoints.size() == 0) r.fail("waypoints", "needs at least one waypoint");
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const std::string key = "waypoints[" + std::to_string(i) + "]";
    const YAML::Node& w = waypoints[i];
    r.only_keys(w, key, {"position", "duration_s", "yaw_rad"});
    if (!w["position"]) r.fail(key + ".position", "missing");
    MissionWaypoint wp;
    wp.position = r.point(w["position"], key + ".position");
    if (!(wp.position.z() > 0.0)) r.fail(key + ".position", "lies on or below the ground z = 0");
    if (w["duration_s"])
      wp.duration_s = r.within(w["duration_s"], key + ".duration_s", 0, 1e5, true);
    if (w["yaw_rad"]) wp.yaw_rad = r.number(w["yaw_rad"], key + ".yaw_rad");
    m.waypoints.push_back(wp);
  }
  double total = m.settle_s;
  for (const auto& w : m.waypoints) total += w.duration_s;
  if (total > 1e5) r.fail("waypoints", "settle_s plus all durations must stay ≤ 1e5 s");
  if (root["pose_sensors"]) {
    const YAML::Node sensors = r.sequence(root["pose_sensors"], "pose_sensors");
    if (sensors.size() == 0) r.fail("pose_sensors", "needs at least one sensor");
    for (std::size_t i = 0; i < sensors.size(); ++i) {
      m.pose_sensors.push_back(
          pose_sensor(r, sensors[i], "pose_sensors[" + std::to_string(i) + "]"));
    }
  } else {
    m.pose_sensors.resize(1);
  }
  if (root["wind"]) {
    const YAML::Node& wind = root["wind"];
    r.only_keys(wind, "wind", {"mean_m_s", "gust_sigma_m_s", "gust_time_constant_s"});
    // A multirotor does not fly in storms: winds beyond kMaxWindSpeed_m_s are input errors.
    if (wind["mean_m_s"]) {
      m.wind.mean_m_s = r.point(wind["mean_m_s"], "wind.mean_m_s", kMaxWindSpeed_m_s);
    }
    if (wind["gust_sigma_m_s"]) {
      m.wind.gust_sigma_m_s =
          r.within(wind["gust_sigma_m_s"], "wind.gust_sigma_m_s", 0, kMaxWindSpeed_m_s, false);
    }
    if (wind["gust_time_constant_s"]) {
      m.wind.gust_time_constant_s =
          r.within(wind["gust_time_constant_s"], "wind.gust_time_constant_s", 0, 1e4, true);
    }
  }
  return m;
}

}  // namespace

void check_mission_inside(const Mission& mission, const map::VoxelGrid& grid,
                          const std::string& source) {
  const Eigen::Vector3d& lo = grid.origin();
  const Eigen::Vector3d hi = lo + grid.size().cast<double>() * grid.resolution();
  const auto inside = [&](const Eigen::Vector3d& p) {
    return (p.array() >= lo.array()).all() && (p.array() < hi.array()).all();
  };
  const auto complain = [&](const std::string& key, const Eigen::Vector3d& p) {
    std::ostringstream s;
    s << source << ": " << key << ": (" << p.x() << ", " << p.y() << ", " << p.z()
      << ") lies outside the map [" << lo.x() << ", " << hi.x() << "] × [" << lo.y() << ", "
      << hi.y() << "] × [" << lo.z() << ", " << hi.z() << "]";
    throw Error(ErrorKind::kBadInput, s.str());
  };
  if (!inside(mission.start_position)) complain("start", mission.start_position);
  for (std::size_t i = 0; i < mission.waypoints.size(); ++i) {
    if (!inside(mission.waypoints[i].position)) {
      complain("waypoints[" + std::to_string(i) + "].position", mission.waypoints[i].position);
    }
  }
}

}  // namespace mavnav::sim
