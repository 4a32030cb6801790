// Flights: a mission flown in the simulator by a named pipeline (`mavnav`, `classic` or
// `straight`), and the seeded side-by-side comparison of pipelines over tasks and seeds that the
// EuRoC Task 4 benchmark asks for.
//
// A MissionWorld is built once per mission — the map's truth (unknown space free, what the judge
// uses) and its planning view (unknown space occupied) — and shared read-only by every flight, so
// the comparison runs flights in parallel. Every flight owns its planner and simulator, and all
// budgets that decide a result are counted, not timed: the results are bit-identical for any
// thread count. Only wall times (planning, real-time factor) vary from run to run.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mavnav/map/distance_field.hpp"
#include "mavnav/map/voxel_grid.hpp"
#include "mavnav/pipeline/harmonic_guidance.hpp"
#include "mavnav/pipeline/pipelines.hpp"
#include "mavnav/sim/controller.hpp"
#include "mavnav/sim/mission.hpp"

namespace mavnav::pipeline {

class MissionWorld {
 public:
  // Loads the mission's map (relative paths against `data_root`), or builds the empty world of
  // `empty_world` when it names none. Throws mavnav::Error (kIo for a missing map).
  MissionWorld(const sim::Mission& mission, const std::filesystem::path& data_root);
  // The world of a map already in memory (a generated one, or loaded by the caller).
  explicit MissionWorld(map::VoxelGrid grid);
  // The physical world for the judge; null for the empty world (the ground plane only).
  [[nodiscard]] const map::DistanceField* truth() const { return truth_.get(); }
  [[nodiscard]] const map::DistanceField& planning() const { return *planning_; }
  [[nodiscard]] const map::VoxelGrid& grid() const { return *grid_; }
  [[nodiscard]] bool has_map() const { return truth_ != nullptr; }

 private:
  std::unique_ptr<map::VoxelGrid> grid_;
  std::unique_ptr<map::DistanceField> truth_;
  std::unique_ptr<map::DistanceField> planning_;
};

// Why no pipeline can fly `mission` in `world`, or empty: a waypoint that lies in blocked space of
// the planning view, or that no path through free space (radius 0) joins to the start (for a
// ground start, to the first free voxel above it). `source` names the mission in the reason.
// The empty world (no map) always passes. Throws mavnav::Error(kBadInput) naming `source` when the
// start itself lies in blocked space (a ground start: with no free voxel above it).
std::string unreachable_waypoint(const sim::Mission& mission, const MissionWorld& world,
                                 const std::string& source);

// "mavnav", "classic", "straight".
std::vector<std::string> pipeline_names();

struct FlightOptions {
  std::string pipeline = "mavnav";
  std::uint64_t seed = 1;
  // `mavnav`: planning radius and trajectory limits. 10 m/s and 8 m/s² leave the vehicle's tilt,
  // thrust and body-rate limits to bind; the terminal warp keeps the braking out of the 0.1 m
  // ball where the judge scores the angular rate (docs/sim.md, "Benchmark"). One-segment legs
  // (open space) fly the envelope profile with the straight_leg limits (docs/pipeline.md).
  double radius_m = 0.6;
  double max_speed_m_s = 10.0;
  double max_acceleration_m_s2 = 8.0;
  double acceleration_lead_s = 0.0;                     // PipelineOptions::acceleration_lead_s
  double terminal_time_constant_s = 0.85;               // PipelineOptions::terminal_time_constant_s
  double max_segment_length_m = 6.0;                    // PipelineOptions::max_segment_length_m
  double trajectory_max_tilt_rad = 0.7853981633974483;  // PipelineOptions::trajectory_max_tilt_rad
  double trajectory_max_body_rate_rad_s = 3.0;  // PipelineOptions::trajectory_max_body_rate_rad_s
  double thrust_limit_fraction = 1.0;           // PipelineOptions::thrust_limit_fraction
  bool straight_legs = true;                    // PipelineOptions::straight_legs
  // PipelineOptions::straight_leg, with the thrust kept to 0.8 of the rotors' maximum while
  // accelerating and 0.75 while braking (0.9 / 0.85 clamped rotors for 0.03–0.06 s a leg): the
  // rest is the attitude loop's torque margin.
  traj::StraightLegOptions straight_leg = [] {
    traj::StraightLegOptions o;
    o.thrust_limit_fraction = 0.8;
    o.braking_thrust_limit_fraction = 0.75;
    return o;
  }();
  // PipelineOptions::straight_terminal_time_constant_s: 1.75 s arrives nearly level and still
  // (11.5 points on every t4.1/t4.2 seed, docs/sim.md "Arrival"); 0.5 s settled 1.3 s sooner
  // but entered the ball pitching back at 0.6–1.1 rad/s.
  double straight_terminal_time_constant_s = 1.75;
  // The controller of the `mavnav` flights: sim::LeeGains with the tilt clamp at 65° (RotorS'
  // Lee controller has none; 60° is our default): the one-segment legs plan up to 62°, and the
  // attitude transients of their acceleration/braking flips overshoot by a few degrees.
  // `classic` and `straight` always fly with sim::LeeGains{}: the baseline stays the report's
  // method. The integral of the position error (1 N/(m·s), LeeGains::position_integral) takes
  // out steady wind: slow (its pole near −0.19 rad/s) so that it learns the wind while hovering
  // and barely reacts to the arrival transients (3 N/(m·s) cost 0.75 points in calm air).
  sim::LeeGains controller = [] {
    sim::LeeGains gains;
    gains.max_tilt_rad = VehicleParams{}.controller_max_tilt_rad;  // 65°
    gains.position_integral.setConstant(1.0);
    // Softer horizontal gains at rest in the settling ball: the hover angular-rate floor drops
    // from ≈ 0.018 to ≈ 0.010 rad/s (the judge's 3-point band ends at 0.02).
    gains.hover_position_xy = 2.5;
    gains.hover_velocity_xy = 3.0;
    return gains;
  }();
  // SafeguardOptions::potential_field, for every pipeline.
  bool potential_field = false;
  // With potential_field: push along the ascent of each leg goal's harmonic potential instead of
  // ∇clearance (HarmonicGuidance, `--potential-field harmonic`); fly() solves the fields, or uses
  // `harmonic_guidance` when set (compare() solves them once per mission).
  bool harmonic_potential_field = false;
  HarmonicGuidanceOptions harmonic;
  std::shared_ptr<const HarmonicGuidance> harmonic_guidance;
  // SafeguardOptions::emergency_stop; unset: on for `mavnav` and `straight`, off for `classic`,
  // which flies as the seed report did (its stops and re-plans from beside an obstacle make the
  // greedy walk worse: docs/sim.md, "Benchmark").
  std::optional<bool> emergency_stop;
  bool keep_log = true;  // false drops MissionResult::log after scoring (comparisons)
};

// The leg planner options of a `mavnav` flight: FlightOptions' radius, limits and trajectory
// shape, and the counted budget that keeps a flight deterministic (the wall-time budget is only a
// backstop). Front ends that fly legs themselves (the ROS planner node) plan with these.
PipelineOptions mavnav_pipeline_options(const FlightOptions& options);

// The simulator configuration a flight of options.pipeline uses: the emergency stop sits below
// the smallest planning radius (0.33 m body + 0.1 m, looking 0.2 s ahead; sim::SafeguardOptions'
// defaults are 0.2 m and 0.5 s, for blind legs), so that it guards against tracking errors, not
// against the plan itself.
sim::MissionConfig flight_config(const FlightOptions& options, const MissionWorld& world);

struct Flight {
  std::string pipeline;
  sim::MissionResult result;
  // A flight without a prior map (Mission::prior_map false): the live map's figures as JSON
  // (LiveFlightStats::to_json), empty otherwise.
  std::string live_map_json;
  double wall_s = 0.0;            // run_mission's wall time, planning included
  double real_time_factor = 0.0;  // simulated / wall time
  std::vector<HarmonicGuidance::LegField> harmonic_fields;  // per leg, harmonic potential field
};

// Throws mavnav::Error(kBadInput) for an unknown pipeline, and what run_mission throws. A mission
// without a prior map flies `mavnav` on pipeline::LiveMapPipeline (live_flight.hpp) with the
// emergency stop off (it reads the true map); other pipelines are refused for it.
Flight fly(const sim::Mission& mission, const MissionWorld& world, const FlightOptions& options);

// One flight of a comparison, reduced to the benchmark's figures.
struct FlightSummary {
  std::string task;
  std::string pipeline;
  std::uint64_t seed = 0;
  double points = 0.0;
  int settled = 0;  // waypoints settled
  int waypoints = 0;
  double total_settling_s = 0.0;  // Σ scored settling times (unsettled: 1.01·cap)
  double position_rms_m = 0.0;    // RMS over the averaged waypoints of their position RMS
  double energy_j = 0.0;          // whole flight
  double transit_energy_j = 0.0;  // Σ per waypoint: publication → settled
  int collisions = 0;             // contact episodes
  double min_clearance_m = 0.0;
  double planning_s = 0.0;
  double wall_s = 0.0;
  double real_time_factor = 0.0;
};

// One (task, pipeline) cell over all seeds.
struct ComparisonRow {
  std::string task;
  std::string pipeline;
  int flights = 0;
  double mean_points = 0.0;
  double min_points = 0.0;
  int settled = 0;  // over all flights
  int waypoints = 0;
  double mean_total_settling_s = 0.0;
  double position_rms_m = 0.0;  // RMS over flights
  double mean_energy_j = 0.0;
  double mean_transit_energy_j = 0.0;
  int collisions = 0;  // over all flights
  int flights_collided = 0;
  double mean_planning_s = 0.0;
  double real_time_factor = 0.0;  // Σ simulated / Σ wall
};

struct ComparisonOptions {
  std::vector<std::string> tasks{"t4.1", "t4.2", "t4.3"};
  // Own missions, flown instead of `tasks` when not empty (rows named by Mission::name).
  std::vector<sim::Mission> missions;
  std::vector<std::string> pipelines{"mavnav", "classic"};
  std::vector<std::uint64_t> seeds{1};
  int threads = 1;
  FlightOptions flight;  // pipeline and seed are set per flight
  std::filesystem::path data_root = ".";
};

struct Comparison {
  std::vector<FlightSummary> flights;  // task-major, then pipeline, then seed
  std::vector<ComparisonRow> rows;     // task-major, then pipeline
};

// Flies every (task, pipeline, seed) on `threads` threads. Throws mavnav::Error on an unknown
// task or pipeline, an empty list or threads < 1.
Comparison compare(const ComparisonOptions& options);

FlightSummary summarize(const std::string& task, const Flight& flight);

}  // namespace mavnav::pipeline
