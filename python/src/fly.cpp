// mavnav.fly(): one mission flown in the simulator by a named pipeline (pipeline::fly, what
// `mavnav fly` calls), returning the CLI's JSON result and the 100 Hz flight log as an array.
#include <pybind11/stl.h>

#include <array>
#include <cmath>
#include <filesystem>

#include "bindings.hpp"
#include "mavnav/core/error.hpp"
#include "mavnav/pipeline/flight.hpp"
#include "mavnav/sim/mission.hpp"
#include "mavnav/sim/scoring.hpp"

namespace mavnav::python {

namespace {

// The columns of sim::write_log_csv, in its order.
constexpr std::array<const char*, 27> kLogColumns = {
    "t",    "x",    "y",  "z",  "qw", "qx",    "qy",    "qz",    "vx",
    "vy",   "vz",   "wx", "wy", "wz", "est_x", "est_y", "est_z", "sp_x",
    "sp_y", "sp_z", "w1", "w2", "w3", "w4",    "w5",    "w6",    "wp"};

struct PyFlight {
  py::object result;  // dict
  py::array log;      // (N, 27)
};

py::array log_array(const std::vector<sim::LogRow>& log) {
  py::array_t<double> out(
      {static_cast<py::ssize_t>(log.size()), static_cast<py::ssize_t>(kLogColumns.size())});
  double* cell = out.mutable_data();
  for (const sim::LogRow& r : log) {
    *cell++ = r.t_s;
    for (int i = 0; i < 3; ++i) *cell++ = r.position[i];
    for (int i = 0; i < 4; ++i) *cell++ = r.attitude_wxyz[i];
    for (int i = 0; i < 3; ++i) *cell++ = r.velocity[i];
    for (int i = 0; i < 3; ++i) *cell++ = r.body_rate[i];
    for (int i = 0; i < 3; ++i) *cell++ = r.estimated_position[i];
    for (int i = 0; i < 3; ++i) *cell++ = r.setpoint_position[i];
    for (const double w : r.rotor_speed_rad_s) *cell++ = w;
    *cell++ = r.waypoint;
  }
  return out;
}

PyFlight fly_binding(const py::object& task, const py::object& mission_file,
                     const py::object& map_path, const std::string& pipeline_name,
                     std::uint64_t seed, const py::object& wind, const py::object& radius,
                     const py::object& vmax, const py::object& amax, bool potential_field,
                     const py::object& emergency_stop, const py::object& data_root, bool log) {
  if (!task.is_none() && !mission_file.is_none()) {
    raise_bad_input("task and mission exclude each other");
  }
  pipeline::FlightOptions options;
  options.pipeline = pipeline_name;
  options.seed = seed;
  options.potential_field = potential_field;
  options.keep_log = log;
  if (!emergency_stop.is_none()) options.emergency_stop = emergency_stop.cast<bool>();
  for (const auto& [value, target, name] :
       {std::tuple{&radius, &options.radius_m, "radius"},
        std::tuple{&vmax, &options.max_speed_m_s, "vmax"},
        std::tuple{&amax, &options.max_acceleration_m_s2, "amax"}}) {
    if (value->is_none()) continue;
    const double v = value->cast<double>();
    if (!std::isfinite(v) || v <= 0.0) {
      raise_bad_input(std::string(name) + ": must be a positive finite number");
    }
    *target = v;
  }
  std::optional<double> wind_m_s;
  if (!wind.is_none()) {
    wind_m_s = wind.cast<double>();
    if (!std::isfinite(*wind_m_s)) raise_bad_input("wind: must be a finite number");
  }
  const std::filesystem::path root = data_root.is_none()
                                         ? std::filesystem::path(MAVNAV_DATA_ROOT)
                                         : std::filesystem::path(data_root.cast<std::string>());
  const std::string task_name = task.is_none() ? std::string("t4.3") : task.cast<std::string>();
  const std::string mission_name =
      mission_file.is_none() ? std::string() : mission_file.cast<std::string>();
  const std::string map_name = map_path.is_none() ? std::string() : map_path.cast<std::string>();

  pipeline::Flight flight;
  bool stop = false;
  {
    const py::gil_scoped_release no_gil;
    sim::Mission mission =
        mission_name.empty() ? sim::make_task(task_name) : sim::load_mission(mission_name);
    const std::string source = mission_name.empty() ? task_name : mission_name;
    if (!map_name.empty()) mission.map_path = std::filesystem::absolute(map_name);
    if (wind_m_s) {
      // As `mavnav fly --wind`: a mean along +x with gusts of a fifth of it.
      mission.wind.mean_m_s = Eigen::Vector3d(*wind_m_s, 0.0, 0.0);
      mission.wind.gust_sigma_m_s = std::abs(*wind_m_s) / 5.0;
    }
    const pipeline::MissionWorld world(mission, root);
    if (world.has_map()) sim::check_mission_inside(mission, world.grid(), source);
    flight = pipeline::fly(mission, world, options);
    stop = pipeline::flight_config(options, world).safeguard.emergency_stop;
  }
  py::dict result = json_to_python(flight.result.to_json());
  result["pipeline"] = pipeline_name;
  result["potential_field"] = options.potential_field;
  // The CLI's `--potential-field harmonic` is not offered here (yet): local or none.
  result["potential_field_kind"] = options.potential_field ? "local" : "none";
  result["emergency_stop"] = stop;
  result["wall_s"] = flight.wall_s;
  result["real_time_factor"] = flight.real_time_factor;
  return {std::move(result), log_array(flight.result.log)};
}

}  // namespace

void bind_fly(py::module_& m) {
  py::class_<PyFlight>(m, "Flight", "A simulated mission: its score and its flight log.")
      .def_readonly("result", &PyFlight::result,
                    "The result document `mavnav fly --json` prints (score, per-waypoint "
                    "settling, energy, collisions, legs, sensor events, ...), as a dict.")
      .def_readonly("log", &PyFlight::log,
                    "The 100 Hz flight log, an (N, 27) float64 array with the columns of "
                    "`log_columns` (those of `mavnav fly --log`).")
      .def_property_readonly_static(
          "log_columns",
          [](const py::object&) {
            py::tuple names(kLogColumns.size());
            for (std::size_t i = 0; i < kLogColumns.size(); ++i) names[i] = kLogColumns[i];
            return names;
          },
          "Names of the log's columns: t, x, y, z, qw..qz, vx..vz, wx..wz (body rates), "
          "est_x..est_z (estimate), sp_x..sp_z (setpoint), w1..w6 (rotor speeds), wp (active "
          "waypoint, -1 before the first).")
      .def(
          "column",
          [](const PyFlight& f, const std::string& name) -> py::object {
            for (std::size_t i = 0; i < kLogColumns.size(); ++i) {
              if (name == kLogColumns[i]) {
                return f.log[py::make_tuple(py::slice(py::none(), py::none(), py::none()),
                                            static_cast<py::ssize_t>(i))];
              }
            }
            raise_bad_input("column: no log column '" + name + "'");
          },
          py::arg("name"), "One column of the log by name, a view (N,).")
      .def("__repr__", [](const PyFlight& f) {
        return "<mavnav.Flight " + py::str(f.result["task"]).cast<std::string>() + ", " +
               std::to_string(f.log.shape(0)) + " log rows>";
      });

  m.def("fly", &fly_binding, py::kw_only(), py::arg("task") = py::none(),
        py::arg("mission") = py::none(), py::arg("map") = py::none(),
        py::arg("pipeline") = "mavnav", py::arg("seed") = std::uint64_t{1},
        py::arg("wind") = py::none(), py::arg("radius") = py::none(), py::arg("vmax") = py::none(),
        py::arg("amax") = py::none(), py::arg("potential_field") = false,
        py::arg("emergency_stop") = py::none(), py::arg("data_root") = py::none(),
        py::arg("log") = true,
        "Flies a EuRoC Task 4 mission (`task` 't4.1', 't4.2', 't4.3'; default 't4.3') or a "
        "mission file (`mission`, YAML) in the simulator with a pipeline ('mavnav', 'classic', "
        "'straight'), like `mavnav fly`: `map` replaces the mission's map, `wind` adds a mean "
        "wind along +x (m/s), `radius`/`vmax`/`amax` tune the mavnav pipeline, `data_root` is "
        "where the tasks' map paths resolve (default: the source tree). Deterministic for a "
        "seed. Runs without the GIL. Returns a Flight (result dict + log array).");
  m.def("pipeline_names", &pipeline::pipeline_names, "The flight pipelines.");
  m.def("task_names", &sim::task_names, "The built-in EuRoC Task 4 missions.");
}

}  // namespace mavnav::python
