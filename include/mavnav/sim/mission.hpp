// Missions: the EuRoC Task 4 flights (t4.1, t4.2, t4.3) as data, and the runner that flies one in
// the simulator and scores it — mavnav's own judge.
//
// A mission starts with a settle phase (hovering at the start, or — when the start lies on the
// ground — a vertical take-off to the first height with clearance, checked against the map), then
// publishes its waypoints one at a time. At each publication the runner asks a LegPlanner for a
// leg from the *estimated* position: either a time-parametrised Reference (trajectory mode) or a
// list of waypoints flown one after another, switching when within `waypoint_switch_radius_m`
// (the seed report's mode). Planners are plugged in through LegPlanner; StraightLinePlanner is the
// built-in one (minimum-jerk straight lines), enough for the empty world.
//
// Everything runs in simulated time on one thread at a fixed physics step: the same mission,
// config and seed give a bit-identical log and result. Planning wall time is measured and
// reported but does not advance simulated time.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "mavnav/core/vehicle.hpp"
#include "mavnav/map/distance_field.hpp"
#include "mavnav/sim/controller.hpp"
#include "mavnav/sim/dynamics.hpp"
#include "mavnav/sim/estimator.hpp"
#include "mavnav/sim/scoring.hpp"
#include "mavnav/sim/sensors.hpp"

namespace mavnav::sim {

struct MissionWaypoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world, m
  double duration_s = 60.0;                            // time until the next waypoint is published
  double yaw_rad = 0.0;
};

struct Mission {
  std::string name;
  Eigen::Vector3d start_position = Eigen::Vector3d::Zero();
  bool start_on_ground = false;  // resting, rotors stopped; take-off before the first leg
  double settle_s = 30.0;
  double takeoff_height_m = 1.0;  // take-off climbs at least to start.z + this
  std::vector<MissionWaypoint> waypoints;
  std::vector<PoseSensorParams> pose_sensors;
  ImuParams imu;
  WindParams wind;
  // Map of the world (relative paths resolve against MissionConfig::data_root); empty: an empty
  // world. The ground plane z = 0 is an obstacle in either case.
  std::filesystem::path map_path;
  // false (`prior_map: none`, `fly --prior-map none`): the vehicle starts knowing nothing of the
  // map and builds it with its depth camera (pipeline/live_flight.hpp); the judge still uses it.
  bool prior_map = true;
};

// "t4.1", "t4.2", "t4.3". Throws mavnav::Error(kBadInput) for other names.
Mission make_task(const std::string& name);
std::vector<std::string> task_names();

// Reads a mission file (YAML; schema in docs/sim.md): name, map, start, start_on_ground,
// settle_s, takeoff_height_m, waypoints (position, duration_s, yaw_rad), pose_sensors (with
// failures) and wind. A relative `map` resolves against the file's folder. Strict: throws
// mavnav::Error naming the file and the key — kIo when the file cannot be read, kBadInput for
// malformed YAML, unknown or missing keys, wrong types, non-finite or out-of-range numbers and
// waypoints below the ground plane.
Mission load_mission(const std::filesystem::path& file);
// The same from a stream; `file` names the source in messages and anchors a relative `map`.
Mission read_mission(std::istream& in, const std::filesystem::path& file);

// The strongest mean wind or gust sigma a mission (or `fly --wind`) may ask for: a multirotor of
// this class does not fly in a storm, and the simulation's numbers stay finite.
inline constexpr double kMaxWindSpeed_m_s = 30.0;

// Throws mavnav::Error(kBadInput) naming `source` and the key when the start or a waypoint lies
// outside the map's box.
void check_mission_inside(const Mission& mission, const map::VoxelGrid& grid,
                          const std::string& source);

struct Leg {
  enum class Mode { kTrajectory, kWaypoints };
  Mode mode = Mode::kTrajectory;
  Reference reference;      // trajectory mode: setpoint at time since the leg started
  double duration_s = 0.0;  // trajectory mode: reference time after which it holds its end
  std::vector<Eigen::Vector3d> waypoints;  // waypoint mode, world frame
  double yaw_rad = 0.0;                    // waypoint mode
};

class LegPlanner {
 public:
  virtual ~LegPlanner() = default;
  // A leg from the estimated position to `to`, planned at mission time t_now_s; nullopt when no
  // leg can be found (the vehicle then holds its position until the next waypoint).
  virtual std::optional<Leg> plan_leg(const Eigen::Vector3d& from_estimate,
                                      const Eigen::Vector3d& to, double t_now_s) = 0;
  // What the last plan_leg did, for the flight's report (e.g. why a waypoint is unreachable);
  // empty when the planner does not say.
  [[nodiscard]] virtual std::string outcome() const { return {}; }
};

// Minimum-jerk straight lines, blind to obstacles.
class StraightLinePlanner : public LegPlanner {
 public:
  explicit StraightLinePlanner(double max_speed_m_s = 6.0, double max_accel_m_s2 = 5.0)
      : max_speed_m_s_(max_speed_m_s), max_accel_m_s2_(max_accel_m_s2) {}
  std::optional<Leg> plan_leg(const Eigen::Vector3d& from_estimate, const Eigen::Vector3d& to,
                              double t_now_s) override;

 private:
  double max_speed_m_s_;
  double max_accel_m_s2_;
};

struct SafeguardOptions {
  // Repulsion from obstacles closer than influence_m, added to the commanded acceleration:
  // gain·(influence − clearance)·∇clearance/|∇clearance| (m/s²). Off by default.
  bool potential_field = false;
  double influence_m = 0.75;
  double repulsion_gain_per_s2 = 8.0;
  // When set, the potential field pushes along this unit direction instead of ∇clearance (same
  // gain and influence): called with the active waypoint's index and the estimated position, e.g.
  // the ascent of the harmonic potential of that waypoint (pipeline::HarmonicGuidance, `fly
  // --potential-field harmonic`; sim may not plan, hence the hook). nullopt (no field there):
  // ∇clearance after all. Called from the flight's thread only.
  std::function<std::optional<Eigen::Vector3d>(int waypoint, const Eigen::Vector3d& position)>
      field_direction;
  // Hold position when p or p + v·horizon comes closer than the collision radius + margin (the
  // margin absorbs the stopping overshoot, so repeated stop/replan cycles cannot creep closer);
  // after the vehicle has stopped for `replan_after_s` the leg is re-planned from there
  // (≤ max_replans). These defaults (r + 0.2 m, 0.5 s) guard a blind leg: the Lee position loop
  // brakes from speed v to rest over ≈ 0.22 s·v, so the look-ahead must exceed that.
  // pipeline::flight_config (`fly`) uses 0.1 m and 0.2 s instead, below every radius its planners
  // plan with (mavnav ≥ 0.45 m): there it guards against tracking errors, not the plan itself.
  bool emergency_stop = true;
  double horizon_s = 0.5;
  double margin_m = 0.2;
  double replan_after_s = 1.0;
  int max_replans_per_leg = 3;
};

class ScanListener;  // sim/scan_listener.hpp

struct MissionConfig {
  std::uint64_t seed = 1;
  VehicleParams vehicle;
  double physics_rate_hz = 1000.0;  // ≥ 500; IMU and controller run at this rate
  double log_rate_hz = 100.0;       // must divide the physics rate
  LeeGains gains;
  EstimatorParams estimator;
  SafeguardOptions safeguard;
  ScoringRules scoring;
  double waypoint_switch_radius_m = 0.1;
  double takeoff_speed_m_s = 1.0;
  double takeoff_accel_m_s2 = 1.0;
  double takeoff_margin_m = 0.2;  // clearance above the collision radius to climb to
  double takeoff_search_m = 10.0;
  // The world map's distance field (UnknownPolicy::kFree is the physical truth). When null and the
  // mission names a map, it is loaded from data_root / map_path.
  const map::DistanceField* field = nullptr;
  std::filesystem::path data_root = ".";
  std::size_t max_recorded_collisions = 1000;
  // Flights without a prior map: when set, the vehicle's depth camera (vehicle.depth_camera)
  // takes a frame at its rate against the true map from take-off on, and the listener may replace
  // the current leg after each one (sim/scan_listener.hpp).
  ScanListener* scan_listener = nullptr;
};

struct Collision {
  double t_s = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double clearance_m = 0.0;
};

struct LegStats {
  double planning_time_s = 0.0;  // wall clock
  bool planned = false;          // the planner returned a leg
  std::string plan_outcome;      // LegPlanner::outcome() after the leg's first plan
  int replans = 0;
  int emergency_stops = 0;
  double energy_j = 0.0;          // from publication to the next publication
  double transit_energy_j = 0.0;  // from publication until settled (the scored settling time)
  double min_clearance_m = 0.0;
  int collisions = 0;  // contact episodes that began during the leg
  // The envelope actually flown: the largest true tilt (angle of the body z axis from the
  // vertical) and the time the controller's rotor commands were clamped (or gave up yaw torque).
  double max_tilt_rad = 0.0;
  double saturated_s = 0.0;
};

struct MissionResult {
  std::string task;
  std::uint64_t seed = 0;
  TaskScore score;
  std::vector<LegStats> legs;
  double energy_j = 0.0;  // Σ_t Σ_rotors |ω|³·k_f·k_m·Δt
  double min_clearance_m = 0.0;
  bool collided = false;
  std::vector<Collision> collisions;  // the first step of each contact episode
  long collision_steps = 0;
  double takeoff_height_m = 0.0;  // z the take-off climbed to (NaN when not on the ground)
  double planning_time_s = 0.0;
  int emergency_stops = 0;
  double max_estimate_error_m = 0.0;  // |p̂ − p| after the settle phase
  double rms_estimate_error_m = 0.0;
  std::vector<SensorEvent> sensor_events;
  int final_active_sensor = 0;
  double simulated_s = 0.0;
  std::vector<LogRow> log;

  // Everything but the log, as a JSON object.
  [[nodiscard]] std::string to_json() const;
};

// Flies the mission. Throws mavnav::Error on invalid configuration, a missing map, or a start
// whose take-off column is blocked.
MissionResult run_mission(const Mission& mission, const MissionConfig& config, LegPlanner& planner);

}  // namespace mavnav::sim
