// The vehicle: physical parameters of the multirotor shared by trajectory generation (limits) and
// the flight simulator (dynamics). Defaults are the AscTec Firefly hexacopter as modelled in
// RotorS (firefly.xacro / firefly.yaml). SI units; body frame x forward, z up.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace mavnav {

// Standard gravity, m/s², RotorS' value; the simulator and the trajectory limits use the same one.
inline constexpr double kGravity = 9.81;

// The forward-looking depth camera of flights without a prior map (sim::DepthCamera): a pinhole
// grid of rays along body x, each returning the range to the first occupied surface.
struct DepthCameraParams {
  double horizontal_fov_rad = 1.5707963267948966;  // 90°
  double vertical_fov_rad = 1.0471975511965976;    // 60°
  int columns = 160;
  int rows = 120;
  double min_range_m = 0.3;
  double max_range_m = 8.0;
  double rate_hz = 30.0;
  // Range noise σ = noise_per_m2 · range² (stereo-like), and the chance a ray returns nothing.
  double noise_per_m2 = 0.001;
  double dropout_probability = 0.01;
};

struct VehicleParams {
  std::string name = "firefly";
  double body_mass_kg = 1.5;
  double rotor_mass_kg = 0.005;
  int rotor_count = 6;
  Eigen::Vector3d inertia_kg_m2{0.0347563, 0.0458929, 0.0977};  // diagonal, body frame
  double arm_length_m = 0.215;
  // Arm angles from body x, counter-clockwise (rad), and spin direction (+1 ccw, −1 cw) per rotor.
  std::vector<double> arm_angles_rad{0.5235987755982988,  1.5707963267948966,  2.6179938779693427,
                                     -2.6179938779693427, -1.5707963267948966, -0.5235987755982988};
  std::vector<int> spin{1, -1, 1, -1, 1, -1};
  double thrust_coefficient = 8.54858e-6;  // F = k_f·ω² (N·s²)
  double moment_coefficient = 0.016;       // rotor drag torque = k_m·F (m)
  double max_rotor_speed_rad_s = 838.0;
  double motor_time_constant_up_s = 0.0125;
  double motor_time_constant_down_s = 0.025;
  double rotor_drag_coefficient = 8.06428e-5;
  double collision_radius_m = 0.33;          // sphere enclosing arms and rotors
  double max_tilt_rad = 0.7853981633974483;  // 45°: kept by trajectories, below the controller's
  double max_body_rate_rad_s = 3.0;
  // The position controller's clamp on the commanded tilt (65°): the flight envelope's edge.
  // Trajectories plan below it (max_tilt_rad; the one-segment legs 62°) so that the feedback
  // keeps a margin; measured on the t4.1 legs the true tilt stays within 1° of it.
  double controller_max_tilt_rad = 1.1344640137963142;
  DepthCameraParams depth_camera;

  [[nodiscard]] double total_mass_kg() const { return body_mass_kg + rotor_count * rotor_mass_kg; }
  [[nodiscard]] double max_thrust_n() const {
    return rotor_count * thrust_coefficient * max_rotor_speed_rad_s * max_rotor_speed_rad_s;
  }
};

// Reads a YAML vehicle file; keys are the field names above, every key optional (defaults kept).
// Throws mavnav::Error on unreadable files, unknown keys or non-physical values.
VehicleParams load_vehicle(const std::filesystem::path& path);
// The same from a stream; `source` names the file in messages.
VehicleParams read_vehicle(std::istream& in, const std::string& source);

}  // namespace mavnav
