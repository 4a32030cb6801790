#include "mavnav/core/vehicle.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>

#include "mavnav/core/error.hpp"

namespace mavnav {
namespace {

double positive(const YAML::Node& node, const std::string& key, const std::string& file) {
  const auto v = node.as<double>();
  if (!std::isfinite(v) || v <= 0.0) {
    throw Error(ErrorKind::kBadInput, file + ": '" + key + "' must be a positive finite number");
  }
  return v;
}

// The optional depth_camera section: every key optional, defaults kept (older files have none).
void read_depth_camera(const YAML::Node& node, const std::string& file, DepthCameraParams& c) {
  if (!node.IsMap()) throw Error(ErrorKind::kBadInput, file + ": 'depth_camera' must be a mapping");
  const std::set<std::string> known = {
      "horizontal_fov_rad", "vertical_fov_rad", "columns", "rows",
      "min_range_m",        "max_range_m",      "rate_hz", "noise_per_m2",
      "dropout_probability"};
  for (const auto& item : node) {
    const auto key = item.first.as<std::string>();
    if (!known.contains(key)) {
      throw Error(ErrorKind::kBadInput, file + ": unknown depth_camera key '" + key + "'");
    }
  }
  const auto number = [&](const char* key, double& out, double lo, double hi) {
    if (!node[key]) return;
    const auto v = node[key].as<double>();
    if (!std::isfinite(v) || v < lo || v > hi) {
      throw Error(ErrorKind::kBadInput, file + ": 'depth_camera." + key + "' must lie in [" +
                                            std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    out = v;
  };
  const auto count = [&](const char* key, int& out) {
    if (!node[key]) return;
    const auto v = node[key].as<int>();
    if (v < 1 || v > 4096) {
      throw Error(ErrorKind::kBadInput,
                  file + ": 'depth_camera." + key + "' must lie in [1, 4096]");
    }
    out = v;
  };
  number("horizontal_fov_rad", c.horizontal_fov_rad, 1e-3, 3.0);
  number("vertical_fov_rad", c.vertical_fov_rad, 1e-3, 3.0);
  count("columns", c.columns);
  count("rows", c.rows);
  number("min_range_m", c.min_range_m, 0.0, 1e3);
  number("max_range_m", c.max_range_m, 1e-3, 1e3);
  number("rate_hz", c.rate_hz, 0.1, 1e3);
  number("noise_per_m2", c.noise_per_m2, 0.0, 1.0);
  number("dropout_probability", c.dropout_probability, 0.0, 1.0);
  if (!(c.min_range_m < c.max_range_m)) {
    throw Error(ErrorKind::kBadInput,
                file + ": 'depth_camera.min_range_m' must be below max_range_m");
  }
}

}  // namespace

VehicleParams load_vehicle(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::kIo, path.string() + ": cannot open vehicle file");
  return read_vehicle(in, path.string());
}

VehicleParams read_vehicle(std::istream& in, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(in);
  } catch (const YAML::Exception& e) {
    throw Error(ErrorKind::kBadInput, file + ": " + e.what());
  }
  VehicleParams v;
  if (!root || root.IsNull()) return v;
  if (!root.IsMap()) throw Error(ErrorKind::kBadInput, file + ": expected a mapping of keys");
  const std::set<std::string> known = {"name",
                                       "body_mass_kg",
                                       "rotor_mass_kg",
                                       "rotor_count",
                                       "inertia_kg_m2",
                                       "arm_length_m",
                                       "arm_angles_rad",
                                       "spin",
                                       "thrust_coefficient",
                                       "moment_coefficient",
                                       "max_rotor_speed_rad_s",
                                       "motor_time_constant_up_s",
                                       "motor_time_constant_down_s",
                                       "rotor_drag_coefficient",
                                       "collision_radius_m",
                                       "max_tilt_rad",
                                       "max_body_rate_rad_s",
                                       "controller_max_tilt_rad",
                                       "depth_camera"};
  try {
    for (const auto& item : root) {
      const auto key = item.first.as<std::string>();
      if (!known.contains(key)) {
        std::string message = file + ": unknown vehicle key '";
        message += key;
        message += '\'';
        throw Error(ErrorKind::kBadInput, message);
      }
    }
    if (root["name"]) v.name = root["name"].as<std::string>();
    if (root["body_mass_kg"]) v.body_mass_kg = positive(root["body_mass_kg"], "body_mass_kg", file);
    if (root["rotor_mass_kg"]) v.rotor_mass_kg = root["rotor_mass_kg"].as<double>();
    if (root["inertia_kg_m2"]) {
      const auto i = root["inertia_kg_m2"].as<std::vector<double>>();
      if (i.size() != 3 || i[0] <= 0 || i[1] <= 0 || i[2] <= 0) {
        throw Error(ErrorKind::kBadInput,
                    file + ": 'inertia_kg_m2' must be three positive numbers");
      }
      v.inertia_kg_m2 = {i[0], i[1], i[2]};
    }
    if (root["arm_length_m"]) v.arm_length_m = positive(root["arm_length_m"], "arm_length_m", file);
    if (root["arm_angles_rad"]) v.arm_angles_rad = root["arm_angles_rad"].as<std::vector<double>>();
    if (root["spin"]) v.spin = root["spin"].as<std::vector<int>>();
    if (root["rotor_count"]) v.rotor_count = root["rotor_count"].as<int>();
    if (root["thrust_coefficient"]) {
      v.thrust_coefficient = positive(root["thrust_coefficient"], "thrust_coefficient", file);
    }
    if (root["moment_coefficient"]) {
      v.moment_coefficient = positive(root["moment_coefficient"], "moment_coefficient", file);
    }
    if (root["max_rotor_speed_rad_s"]) {
      v.max_rotor_speed_rad_s =
          positive(root["max_rotor_speed_rad_s"], "max_rotor_speed_rad_s", file);
    }
    if (root["motor_time_constant_up_s"]) {
      v.motor_time_constant_up_s =
          positive(root["motor_time_constant_up_s"], "motor_time_constant_up_s", file);
    }
    if (root["motor_time_constant_down_s"]) {
      v.motor_time_constant_down_s =
          positive(root["motor_time_constant_down_s"], "motor_time_constant_down_s", file);
    }
    if (root["rotor_drag_coefficient"]) {
      v.rotor_drag_coefficient = root["rotor_drag_coefficient"].as<double>();
    }
    if (root["collision_radius_m"]) {
      v.collision_radius_m = positive(root["collision_radius_m"], "collision_radius_m", file);
    }
    if (root["max_tilt_rad"]) v.max_tilt_rad = positive(root["max_tilt_rad"], "max_tilt_rad", file);
    if (root["max_body_rate_rad_s"]) {
      v.max_body_rate_rad_s = positive(root["max_body_rate_rad_s"], "max_body_rate_rad_s", file);
    }
    if (root["controller_max_tilt_rad"]) {
      v.controller_max_tilt_rad =
          positive(root["controller_max_tilt_rad"], "controller_max_tilt_rad", file);
    }
    if (root["depth_camera"]) read_depth_camera(root["depth_camera"], file, v.depth_camera);
  } catch (const YAML::Exception& e) {
    throw Error(ErrorKind::kBadInput, file + ": " + e.what());
  }
  if (v.controller_max_tilt_rad >= 1.5707963267948966) {
    throw Error(ErrorKind::kBadInput, file + ": 'controller_max_tilt_rad' must be below π/2");
  }
  const auto n = static_cast<std::size_t>(v.rotor_count);
  if (v.rotor_count < 3 || v.arm_angles_rad.size() != n || v.spin.size() != n) {
    throw Error(ErrorKind::kBadInput,
                file + ": 'rotor_count' must be ≥ 3 and match 'arm_angles_rad' and 'spin'");
  }
  return v;
}

}  // namespace mavnav
