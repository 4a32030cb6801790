// mavnav.plan() and mavnav.Route: one query through pipeline::plan_route, the composition the CLI's
// `mavnav plan` runs (plan → simplify → push-away → verify → metrics → optional trajectory), and
// bench_scen(), the loop of `mavnav bench scen`.
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "bindings.hpp"
#include "mavnav/core/error.hpp"
#include "mavnav/core/vehicle.hpp"
#include "mavnav/path/simplify.hpp"
#include "mavnav/pipeline/route.hpp"
#include "mavnav/plan/scenario.hpp"
#include "mavnav/traj/min_snap.hpp"
#include "mavnav/traj/trajectory.hpp"

namespace mavnav::python {

namespace {

// A planned route as Python sees it: the library's Route and the setpoint rate it was asked for.
struct PyRoute {
  pipeline::Route route;
  double rate_hz = 100.0;
};

static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "waypoints are viewed as (N, 3)");

py::dict stats_dict(const plan::PlanStats& stats) {
  py::dict d;
  d["expanded"] = stats.expanded;
  d["plan_ms"] = stats.plan_ms;
  return d;
}

py::object path_dict(const pipeline::Route& route) {
  if (!route.path) return py::none();
  const pipeline::PathReport& p = *route.path;
  py::dict d;
  d["raw_length_m"] = p.raw_length_m;
  d["raw_waypoints"] = p.raw_waypoints;
  d["simplify_ms"] = p.simplify_ms;
  d["mean_clearance_m"] = p.mean_clearance_m;
  d["total_turn_rad"] = p.total_turn_rad;
  d["waypoint_count"] = p.waypoint_count;
  d["planned_radius_m"] = p.planned_radius_m;
  d["push_moves"] = p.push_moves;
  return d;
}

// Setpoints t, x, y, z, vx, vy, vz, ax, ay, az, yaw at the route's rate, as (M, 11).
py::object trajectory_samples(const PyRoute& self) {
  const auto& t = self.route.trajectory;
  if (!t || !t->ok()) return py::none();
  const nlohmann::json setpoints = traj::setpoints_json(t->trajectory, self.rate_hz);
  const auto& rows = setpoints.at("rows");
  const auto columns = static_cast<py::ssize_t>(setpoints.at("columns").size());
  py::array_t<double> out({static_cast<py::ssize_t>(rows.size()), columns});
  auto view = out.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < view.shape(0); ++i) {
    const auto& row = rows[static_cast<std::size_t>(i)];
    for (py::ssize_t j = 0; j < columns; ++j) view(i, j) = row[static_cast<std::size_t>(j)];
  }
  return out;
}

// The one-line summary exceptions carry.
std::string describe_failure(const pipeline::Route& route) {
  const plan::PlanResult& r = route.plan;
  std::string what;
  if (r.status != plan::PlanStatus::kOk) {
    what = std::string(plan::to_string(r.status)) + ": " + r.reason;
  } else {
    what = std::string("trajectory ") + traj::to_string(route.trajectory->status) + ": " +
           route.trajectory->reason;
  }
  char numbers[160];
  std::snprintf(numbers, sizeof numbers, " (planner %s, radius %g m; %lld expansions, %.3f ms)",
                route.planner.c_str(), route.radius_m, static_cast<long long>(r.stats.expanded),
                r.stats.plan_ms);
  return what + numbers;
}

[[noreturn]] void raise_for(const py::object& route_object, const pipeline::Route& route) {
  const auto& types = exception_types();
  py::handle type = types.no_path;
  switch (route.plan.status) {
    case plan::PlanStatus::kBudgetExhausted:
      type = types.budget_exceeded;
      break;
    case plan::PlanStatus::kInvalidQuery:
      type = types.bad_input;
      break;
    case plan::PlanStatus::kOk:
    case plan::PlanStatus::kNoPath:
      break;
  }
  py::dict attributes;
  attributes["route"] = route_object;
  attributes["status"] = plan::to_string(route.plan.status);
  raise_with(type, describe_failure(route), attributes);
}

// plan()'s keyword arguments as the library's options.
pipeline::RouteOptions route_options(const std::string& planner, double radius, double budget_ms,
                                     const py::object& max_expansions, double snap,
                                     std::uint64_t seed, const py::object& params,
                                     const std::string& simplify, double push_away,
                                     double push_max_lengthen, bool trajectory, double prefer_extra,
                                     double vmax, double amax, double rate,
                                     const py::object& vehicle) {
  pipeline::RouteOptions o;
  o.planner = planner;
  o.radius_m = radius;
  o.budget_ms = budget_ms;
  if (!max_expansions.is_none()) o.max_expansions = max_expansions.cast<std::int64_t>();
  o.snap_m = snap;
  o.seed = seed;
  if (!params.is_none()) {
    for (const auto& [name, value] : params.cast<py::dict>()) {
      const double v = value.cast<double>();
      if (!std::isfinite(v)) {
        raise_bad_input("params: " + name.cast<std::string>() + " must be a finite number");
      }
      o.params[name.cast<std::string>()] = v;
    }
  }
  if (!path::parse_simplification(simplify, o.simplification)) {
    raise_bad_input("simplify: expected 'none', 'collinear', 'shortcut' or 'taut', got '" +
                    simplify + "'");
  }
  o.push_away_m = push_away;
  o.push_max_lengthening = push_max_lengthen;
  o.trajectory = trajectory;
  o.prefer_extra_m = prefer_extra;
  o.max_speed_m_s = vmax;
  o.max_acceleration_m_s2 = amax;
  o.rate_hz = rate;
  if (!vehicle.is_none()) o.vehicle = load_vehicle(vehicle.cast<std::string>());
  return o;
}

py::object plan_binding(Map& map, const py::object& start, const py::object& goal,
                        const std::string& planner, double radius, double budget_ms,
                        const py::object& max_expansions, double snap, std::uint64_t seed,
                        const py::object& params, const std::string& simplify, double push_away,
                        double push_max_lengthen, bool trajectory, double prefer_extra, double vmax,
                        double amax, double rate, const py::object& vehicle, bool check) {
  const Eigen::Vector3d a = to_point(start, "start");
  const Eigen::Vector3d b = to_point(goal, "goal");
  const pipeline::RouteOptions options = route_options(
      planner, radius, budget_ms, max_expansions, snap, seed, params, simplify, push_away,
      push_max_lengthen, trajectory, prefer_extra, vmax, amax, rate, vehicle);
  auto result = std::make_unique<PyRoute>();
  result->rate_hz = rate;
  {
    const py::gil_scoped_release no_gil;
    const Map::PlannerLease lease = map.lease_planner(options.planner, options.params);
    result->route =
        pipeline::plan_route(lease.planner(), map.field(), a, b, options, &lease.refine_planners());
  }
  const bool ok = result->route.ok();
  py::object route_object = py::cast(std::move(result));
  if (check && !ok) raise_for(route_object, route_object.cast<const PyRoute&>().route);
  return route_object;
}

// For python/bench: `repeats` calls of plan_route in C++ on the map's cached planner, each timed;
// the per-call wall times (s). Same options as plan() with its defaults.
std::vector<double> time_plan_route(Map& map, const py::object& start, const py::object& goal,
                                    int repeats, const std::string& planner, double radius) {
  const Eigen::Vector3d a = to_point(start, "start");
  const Eigen::Vector3d b = to_point(goal, "goal");
  pipeline::RouteOptions options;
  options.planner = planner;
  options.radius_m = radius;
  std::vector<double> seconds;
  seconds.reserve(static_cast<std::size_t>(std::max(repeats, 0)));
  const py::gil_scoped_release no_gil;
  const Map::PlannerLease lease = map.lease_planner(options.planner, options.params);
  for (int i = 0; i < repeats; ++i) {
    const auto started = std::chrono::steady_clock::now();
    const pipeline::Route route =
        pipeline::plan_route(lease.planner(), map.field(), a, b, options, &lease.refine_planners());
    const auto stopped = std::chrono::steady_clock::now();
    if (!route.ok()) throw Error(ErrorKind::kBadInput, "time_plan_route: the query has no route");
    seconds.push_back(std::chrono::duration<double>(stopped - started).count());
  }
  return seconds;
}

py::dict bench_scen_binding(const std::string& path, const std::string& planner_name, int every,
                            double budget_ms, double tolerance) {
  if (every < 1) raise_bad_input("every: must be >= 1");
  if (!std::isfinite(budget_ms) || budget_ms <= 0.0) {
    raise_bad_input("budget_ms: must be a positive number");
  }
  if (!std::isfinite(tolerance) || tolerance < 0.0) {
    raise_bad_input("tolerance: must be a finite number >= 0");
  }
  struct Row {
    std::size_t index;
    double expected_m;
    plan::PlanResult result;
  };
  std::vector<Row> rows;
  double setup_ms = 0.0;
  {
    const py::gil_scoped_release no_gil;
    const plan::ScenarioFile file = plan::load_movingai_scenarios(path);
    const auto load_start = std::chrono::steady_clock::now();
    const map::LoadedMap loaded = map::load_map(file.map_path);
    const map::DistanceField field(loaded.grid, map::UnknownPolicy::kOccupied);
    setup_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - load_start)
            .count();
    auto planner = plan::make_planner(planner_name, field);
    if (!planner) {
      throw Error(ErrorKind::kBadInput, "planner: unknown planner '" + planner_name + "'");
    }
    for (std::size_t i = 0; i < file.scenarios.size(); i += static_cast<std::size_t>(every)) {
      const plan::Scenario& s = file.scenarios[i];
      plan::PlanRequest request;
      request.start = s.start;
      request.goal = s.goal;
      request.radius_m = 0.0;
      request.budget.time_ms = budget_ms;
      rows.push_back({i, s.optimal_length, planner->plan(request)});
    }
  }
  py::list scenarios;
  std::vector<double> times;
  std::int64_t matched = 0;
  std::int64_t expanded = 0;
  double worst = 0.0;
  for (const Row& row : rows) {
    const plan::PlanResult& r = row.result;
    const double error =
        row.expected_m > 0.0 ? (r.length_m - row.expected_m) / row.expected_m : r.length_m;
    const bool ok = r.status == plan::PlanStatus::kOk && std::abs(error) <= tolerance;
    matched += ok ? 1 : 0;
    if (r.status == plan::PlanStatus::kOk) worst = std::max(worst, std::abs(error));
    times.push_back(r.stats.plan_ms);
    expanded += r.stats.expanded;
    py::dict d;
    d["index"] = row.index;
    d["expected_m"] = row.expected_m;
    d["length_m"] = r.length_m;
    d["status"] = plan::to_string(r.status);
    d["plan_ms"] = r.stats.plan_ms;
    d["expanded"] = r.stats.expanded;
    scenarios.append(d);
  }
  std::vector<double> sorted = times;
  std::sort(sorted.begin(), sorted.end());
  double total_ms = 0.0;
  for (const double t : times) total_ms += t;
  py::dict summary;
  summary["file"] = path;
  summary["planner"] = planner_name;
  summary["scenarios"] = times.size();
  summary["matched"] = matched;
  summary["worst_relative_error"] = worst;
  summary["total_ms"] = total_ms;
  summary["median_ms"] = sorted.empty() ? 0.0 : sorted[sorted.size() / 2];
  summary["setup_ms"] = setup_ms;
  summary["expansions"] = expanded;
  summary["expansions_per_s"] = total_ms > 0 ? double(expanded) / (total_ms / 1e3) : 0.0;
  py::dict out;
  out["summary"] = summary;
  out["scenarios"] = scenarios;
  return out;
}

}  // namespace

void bind_plan(py::module_& m) {
  py::class_<PyRoute>(m, "Route",
                      "A planned route: what `mavnav plan` reports (plan() made it through "
                      "pipeline::plan_route, the same composition as the CLI).")
      .def_property_readonly(
          "status", [](const PyRoute& r) { return plan::to_string(r.route.plan.status); },
          "'ok', 'no_path', 'budget_exhausted' or 'invalid_query'.")
      .def_property_readonly(
          "ok", [](const PyRoute& r) { return r.route.ok(); },
          "The plan is ok and, when a trajectory was asked for, so is the trajectory.")
      .def_property_readonly(
          "reason", [](const PyRoute& r) { return r.route.plan.reason; },
          "Why the plan is not ok, in words ('' when ok).")
      .def_property_readonly(
          "planner", [](const PyRoute& r) { return r.route.planner; }, "The planner's name.")
      .def_property_readonly(
          "radius", [](const PyRoute& r) { return r.route.radius_m; },
          "The safety radius every point of the path keeps (m).")
      .def_property_readonly(
          "waypoints",
          [](py::object self) {
            const auto& w = self.cast<const PyRoute&>().route.plan.waypoints;
            constexpr auto kItem = static_cast<py::ssize_t>(sizeof(double));
            const std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(w.size()), 3};
            const std::vector<py::ssize_t> strides{3 * kItem, kItem};
            static const double kNoData = 0.0;  // numpy needs a pointer even for no rows
            py::array view(py::dtype::of<double>(), shape, strides,
                           w.empty() ? &kNoData : w.front().data(), self);
            py::detail::array_proxy(view.ptr())->flags &=
                ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
            return view;
          },
          "The final waypoints, start to goal, as a read-only (N, 3) float64 view (m).")
      .def_property_readonly(
          "length", [](const PyRoute& r) { return r.route.plan.length_m; },
          "Length of the final path (m).")
      .def_property_readonly(
          "min_clearance", [](const PyRoute& r) { return r.route.plan.min_clearance_m; },
          "A lower bound on the final path's clearance (m; inf in open space).")
      .def_property_readonly(
          "stats", [](const PyRoute& r) { return stats_dict(r.route.plan.stats); },
          "Search statistics: {'expanded': nodes, 'plan_ms': wall time of the search}.")
      .def_property_readonly(
          "path", [](const PyRoute& r) { return path_dict(r.route); },
          "Post-processing report (raw length and waypoints, simplify time, mean clearance, "
          "total turn, waypoint count, planned radius, push-away moves); None unless ok.")
      .def_property_readonly("trajectory", &trajectory_samples,
                             "Setpoints of the minimum-snap trajectory at `rate` Hz as an "
                             "(M, 11) float64 array with the columns "
                             "t, x, y, z, vx, vy, vz, ax, ay, az, yaw; None without one.")
      .def_property_readonly(
          "trajectory_result",
          [](const PyRoute& r) -> py::object {
            if (!r.route.trajectory) return py::none();
            return json_to_python(traj::to_json(*r.route.trajectory).dump());
          },
          "The trajectory's status, reason and metrics (the `trajectory` object of "
          "`mavnav plan --json`); None when none was asked for or the plan failed.")
      .def(
          "to_json",
          [](const PyRoute& r, int indent) { return pipeline::to_json(r.route).dump(indent); },
          py::arg("indent") = -1, "The JSON document `mavnav plan --json` prints for this query.")
      .def(
          "to_dict",
          [](const PyRoute& r) { return json_to_python(pipeline::to_json(r.route).dump()); },
          "to_json() as Python objects.")
      .def("__repr__", [](const PyRoute& r) {
        char text[200];
        std::snprintf(text, sizeof text, "<mavnav.Route %s: %zu waypoints, %.3f m, planner %s>",
                      plan::to_string(r.route.plan.status), r.route.plan.waypoints.size(),
                      r.route.plan.length_m, r.route.planner.c_str());
        return std::string(text);
      });

  m.def("plan", &plan_binding, py::arg("map"), py::arg("start"), py::arg("goal"), py::kw_only(),
        py::arg("planner") = "astar", py::arg("radius") = 0.5, py::arg("budget_ms") = 10'000.0,
        py::arg("max_expansions") = py::none(), py::arg("snap") = 0.0,
        py::arg("seed") = std::uint64_t{1}, py::arg("params") = py::none(),
        py::arg("simplify") = std::string(path::to_string(pipeline::RouteOptions{}.simplification)),
        py::arg("push_away") = 0.0, py::arg("push_max_lengthen") = 0.05,
        py::arg("trajectory") = false, py::arg("prefer_extra") = 0.3, py::arg("vmax") = 2.0,
        py::arg("amax") = 2.0, py::arg("rate") = 100.0, py::arg("vehicle") = py::none(),
        py::arg("check") = true,
        "Plans a collision-free path from start to goal (world, m) and post-processes it exactly "
        "as `mavnav plan` does (same options, same defaults; pipeline::plan_route). Raises "
        "NoPath (no path, or no trajectory along it), BudgetExceeded or BadInput (invalid "
        "option or query), each with `.route` for the statistics — unless check=False, which "
        "returns the Route whatever its status. Runs without the GIL; the Map keeps one planner "
        "per (planner, params) and reuses its workspace.");
  m.def("_time_plan_route", &time_plan_route, py::arg("map"), py::arg("start"), py::arg("goal"),
        py::arg("repeats"), py::arg("planner") = "astar", py::arg("radius") = 0.5,
        "Benchmark aid (python/bench): wall time (s) of each of `repeats` C++ plan_route calls.");
  m.def("bench_scen", &bench_scen_binding, py::arg("path"), py::kw_only(),
        py::arg("planner") = "astar", py::arg("every") = 1, py::arg("budget_ms") = 60'000.0,
        py::arg("tolerance") = 1e-6,
        "Runs every `every`-th problem of a Moving AI .3dscen file at radius 0 against its "
        "published optimal length, like `mavnav bench scen --json`: {'summary': {...}, "
        "'scenarios': [{'index', 'expected_m', 'length_m', 'status', 'plan_ms', 'expanded'}]}.");
  m.def("planner_names", &plan::planner_names, "The planners this build offers.");
}

}  // namespace mavnav::python
