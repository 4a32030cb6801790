// The Python module `mavnav._mavnav`: pybind11 bindings over the library (docs/python.md).
//
// What the binding files share: the Map object (a grid, its distance field and the planners made
// for it, one per planner name and parameters, so that repeated plan() calls reuse a planner's
// search workspace), the exception types, and helpers converting between numpy and Eigen.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "mavnav/map/distance_field.hpp"
#include "mavnav/map/map_io.hpp"
#include "mavnav/map/voxel_grid.hpp"
#include "mavnav/pipeline/route.hpp"
#include "mavnav/plan/planner.hpp"

namespace mavnav::python {

namespace py = pybind11;

// mavnav.Error and its subclasses, created once by the module (module.cpp).
struct ExceptionTypes {
  py::handle error;
  py::handle bad_input;
  py::handle no_path;
  py::handle budget_exceeded;
  py::handle resource_limit;
  py::handle io_error;
};
const ExceptionTypes& exception_types();

// Raises `type(message)` with the attributes `attributes` set on the exception instance.
[[noreturn]] void raise_with(py::handle type, const std::string& message,
                             const py::dict& attributes = {});
// Raises mavnav.BadInput(message).
[[noreturn]] void raise_bad_input(const std::string& message);

// A point from any sequence of three finite numbers; raises BadInput naming `what` otherwise.
Eigen::Vector3d to_point(const py::handle& value, const char* what);
map::UnknownPolicy to_unknown_policy(const std::string& text);

// A map loaded once, with its distance field for one unknown-space policy, and the planners made
// for it. Planners are not thread-safe, so the map keeps a pool per (planner, params): a call
// borrows a planner no other call is using, and when all are busy (other Python threads are
// planning) it makes one more, which joins the pool — so N threads planning at once end up with N
// planners, each reusing its search workspace. A planner's workspace changes its speed, never its
// answers, so which planner answers makes no difference to the result.
class Map {
 public:
  Map(map::VoxelGrid grid, map::UnknownPolicy policy, std::string source, std::string format);

  [[nodiscard]] const map::VoxelGrid& grid() const { return *grid_; }
  [[nodiscard]] const map::DistanceField& field() const { return *field_; }
  [[nodiscard]] const std::string& source() const { return source_; }
  [[nodiscard]] const std::string& format() const { return format_; }

  // A planner for (name, params) that the holder uses alone until the lease is destroyed.
  class PlannerLease {
   public:
    PlannerLease(std::unique_lock<std::mutex> lock, plan::Planner& planner,
                 pipeline::RefinePlanners& refine)
        : lock_(std::move(lock)), planner_(&planner), refine_(&refine) {}
    [[nodiscard]] plan::Planner& planner() const { return *planner_; }
    // The route's also_refine planners, kept with this planner (pipeline::plan_route).
    [[nodiscard]] pipeline::RefinePlanners& refine_planners() const { return *refine_; }

   private:
    std::unique_lock<std::mutex> lock_;
    plan::Planner* planner_;
    pipeline::RefinePlanners* refine_;
  };
  // Call without the GIL. Throws mavnav::Error(kBadInput) for an unknown planner or parameter.
  PlannerLease lease_planner(const std::string& name, const plan::PlannerParams& params);
  // How many planners the map keeps over all (planner, params) pools (for tests of the cache).
  [[nodiscard]] std::size_t cached_planners() const;

 private:
  struct CachedPlanner {
    std::mutex busy;
    std::unique_ptr<plan::Planner> planner;
    std::unique_ptr<pipeline::RefinePlanners> refine;
  };
  [[nodiscard]] std::unique_ptr<plan::Planner> make(const std::string& name,
                                                    const plan::PlannerParams& params) const;

  std::unique_ptr<map::VoxelGrid> grid_;  // the field points into it: its address must not move
  std::unique_ptr<map::DistanceField> field_;
  std::string source_;
  std::string format_;
  mutable std::mutex cache_mutex_;
  // Pools by planner name and parameters; entries never move or leave while the map lives.
  std::map<std::string, std::vector<std::unique_ptr<CachedPlanner>>> planners_;
};

// JSON text → Python object (json.loads).
py::object json_to_python(const std::string& text);

void bind_map(py::module_& m);
void bind_plan(py::module_& m);
void bind_fly(py::module_& m);

}  // namespace mavnav::python
