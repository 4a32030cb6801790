// mavnav.Map, load_map(): a grid and its distance field, with numpy views of both.
//
// The grid stores voxel (i, j, k) at linear index i + nx·(j + ny·k): as a numpy array of shape
// (nx, ny, nz) that is Fortran order, so occupancy()[i, j, k] is voxel (i, j, k) and the views
// need no copy.
#include <pybind11/stl.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include "bindings.hpp"
#include "mavnav/core/error.hpp"

namespace mavnav::python {

Map::Map(map::VoxelGrid grid, map::UnknownPolicy policy, std::string source, std::string format)
    : grid_(std::make_unique<map::VoxelGrid>(std::move(grid))),
      field_(std::make_unique<map::DistanceField>(*grid_, policy)),
      source_(std::move(source)),
      format_(std::move(format)) {}

std::unique_ptr<plan::Planner> Map::make(const std::string& name,
                                         const plan::PlannerParams& params) const {
  auto planner = plan::make_planner(name, *field_, params);
  if (!planner) {
    std::string names;
    for (const auto& n : plan::planner_names()) names += (names.empty() ? "" : ", ") + n;
    throw Error(ErrorKind::kBadInput, "planner: unknown planner '" + name + "' (" + names + ")");
  }
  return planner;
}

Map::PlannerLease Map::lease_planner(const std::string& name, const plan::PlannerParams& params) {
  std::string key = name;
  for (const auto& [param, value] : params) {
    key += '\n' + param + '=' + std::to_string(std::bit_cast<std::uint64_t>(value));
  }
  {
    const std::lock_guard cache_lock(cache_mutex_);
    for (const auto& entry : planners_[key]) {
      std::unique_lock busy(entry->busy, std::try_to_lock);
      if (busy.owns_lock()) return {std::move(busy), *entry->planner, *entry->refine};
    }
  }
  // None yet, or all busy: one more, made without holding the cache (that can take a while).
  auto entry = std::make_unique<CachedPlanner>();
  entry->planner = make(name, params);
  entry->refine = std::make_unique<pipeline::RefinePlanners>(*field_);
  std::unique_lock busy(entry->busy);
  plan::Planner& planner = *entry->planner;
  pipeline::RefinePlanners& refine = *entry->refine;
  {
    const std::lock_guard cache_lock(cache_mutex_);
    planners_[key].push_back(std::move(entry));
  }
  return {std::move(busy), planner, refine};
}

std::size_t Map::cached_planners() const {
  const std::lock_guard cache_lock(cache_mutex_);
  std::size_t count = 0;
  for (const auto& [key, pool] : planners_) count += pool.size();
  return count;
}

namespace {

// A read-only numpy view of `count` voxels of T at `data`, in the grid's (nx, ny, nz) Fortran
// layout, keeping `owner` (the Map) alive.
template <typename T>
py::array voxel_view(const map::VoxelGrid& grid, const T* data, py::handle owner) {
  const auto& size = grid.size();
  const auto item = static_cast<py::ssize_t>(sizeof(T));
  py::array view(py::dtype::of<T>(), {size.x(), size.y(), size.z()},
                 {item, item * size.x(), item * size.x() * size.y()}, data, owner);
  // The distance field was computed from the grid: writing into either would break the other.
  py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return view;
}

// Map._hold_planner's handle.
struct PlannerHold {
  explicit PlannerHold(Map::PlannerLease held) : lease(std::move(held)) {}
  std::optional<Map::PlannerLease> lease;
};

std::string policy_name(map::UnknownPolicy p) {
  return map::to_string(p);
}

std::int64_t memory_limit_bytes(const py::object& memory_limit_mb) {
  if (memory_limit_mb.is_none()) return map::kDefaultMemoryLimitBytes;
  const double mb = memory_limit_mb.cast<double>();
  if (!std::isfinite(mb) || mb <= 0.0 || mb > 1e9) {
    raise_bad_input("memory_limit_mb: must be a positive number of MiB");
  }
  return static_cast<std::int64_t>(mb * double(1 << 20));
}

std::unique_ptr<Map> load_map_binding(const std::string& path, const std::string& unknown,
                                      const py::object& crop, const py::object& memory_limit_mb) {
  const map::UnknownPolicy policy = to_unknown_policy(unknown);
  map::LoadOptions options;
  options.memory_limit_bytes = memory_limit_bytes(memory_limit_mb);
  if (!crop.is_none()) {
    const auto corners = crop.cast<std::vector<double>>();
    if (corners.size() != 6) raise_bad_input("crop: expected (x0, y0, z0, x1, y1, z1)");
    for (const double c : corners) {
      if (!std::isfinite(c)) raise_bad_input("crop: expected six finite numbers");
    }
    const Eigen::Vector3d lo(corners[0], corners[1], corners[2]);
    const Eigen::Vector3d hi(corners[3], corners[4], corners[5]);
    if ((hi.array() <= lo.array()).any()) {
      raise_bad_input("crop: each upper corner coordinate must exceed the lower one");
    }
    options.crop = Eigen::AlignedBox3d(lo, hi);
  }
  const py::gil_scoped_release no_gil;
  map::LoadedMap loaded = map::load_map(path, options);
  return std::make_unique<Map>(std::move(loaded.grid), policy, path, map::to_string(loaded.format));
}

std::unique_ptr<Map> map_from_numpy(const py::array& occupancy, double resolution,
                                    const py::object& origin, const std::string& unknown) {
  const map::UnknownPolicy policy = to_unknown_policy(unknown);
  if (occupancy.ndim() != 3) {
    raise_bad_input("occupancy: expected a 3-D array (nx, ny, nz), got " +
                    std::to_string(occupancy.ndim()) + " dimensions");
  }
  const char kind = occupancy.dtype().kind();
  if (kind != 'b' && kind != 'i' && kind != 'u') {
    raise_bad_input(
        "occupancy: expected bool or integer voxel states (0 free, 1 occupied, 2 unknown), got "
        "dtype " +
        std::string(py::str(occupancy.dtype())));
  }
  if (!std::isfinite(resolution) || resolution <= 0.0) {
    raise_bad_input("resolution: must be a positive number (m)");
  }
  const Eigen::Vector3d corner =
      origin.is_none() ? Eigen::Vector3d::Zero() : to_point(origin, "origin");
  for (int axis = 0; axis < 3; ++axis) {
    if (occupancy.shape(axis) < 1 || occupancy.shape(axis) > std::numeric_limits<int>::max()) {
      raise_bad_input("occupancy: every axis needs at least one voxel");
    }
  }
  const map::Index3 size(static_cast<int>(occupancy.shape(0)), static_cast<int>(occupancy.shape(1)),
                         static_cast<int>(occupancy.shape(2)));
  map::check_memory_limit(size, resolution, map::kDefaultMemoryLimitBytes, "occupancy");
  // Any integer width, any strides: one cast into the grid's own layout.
  const auto states =
      py::array_t<std::int64_t, py::array::f_style | py::array::forcecast>::ensure(occupancy);
  if (!states) throw py::error_already_set();
  map::VoxelGrid grid(size, resolution, corner, map::VoxelState::kFree);
  const std::int64_t* values = states.data();
  const std::int64_t count = grid.voxel_count();
  auto cells = grid.states();
  for (std::int64_t i = 0; i < count; ++i) {
    const std::int64_t v = values[i];
    if (v < 0 || v > 2) {
      const map::Index3 at = grid.index_from_linear(i);
      raise_bad_input("occupancy[" + std::to_string(at.x()) + ", " + std::to_string(at.y()) + ", " +
                      std::to_string(at.z()) + "] = " + std::to_string(v) +
                      ": voxel states are 0 (free), 1 (occupied) or 2 (unknown)");
    }
    cells[static_cast<std::size_t>(i)] = static_cast<map::VoxelState>(v);
  }
  const py::gil_scoped_release no_gil;
  return std::make_unique<Map>(std::move(grid), policy, "<numpy>", "numpy");
}

py::object clearance_at(const Map& self, const py::object& points) {
  const auto p = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(points);
  if (!p) throw py::error_already_set();
  const bool single = p.ndim() == 1 && p.shape(0) == 3;
  if (!single && (p.ndim() != 2 || p.shape(1) != 3)) {
    raise_bad_input("points: expected an (N, 3) array of world points (or one point)");
  }
  const py::ssize_t n = single ? 1 : p.shape(0);
  py::array_t<double> out(n);
  const double* in = p.data();
  double* result = out.mutable_data();
  {
    const py::gil_scoped_release no_gil;
    for (py::ssize_t i = 0; i < n; ++i) {
      const Eigen::Vector3d q(in[3 * i], in[3 * i + 1], in[3 * i + 2]);
      result[i] = q.allFinite() ? self.field().clearance(q) : std::nan("");
    }
  }
  if (single) return py::float_(result[0]);
  return out;
}

}  // namespace

void bind_map(py::module_& m) {
  py::class_<PlannerHold>(m, "_PlannerHold").def("release", [](PlannerHold& hold) {
    hold.lease.reset();
  });
  py::class_<Map>(
      m, "Map",
      "A dense voxel map (world frame, metres) and its Euclidean distance field for one "
      "unknown-space policy. Voxel (i, j, k) is the cube [origin + (i, j, k)·resolution, "
      "origin + (i+1, j+1, k+1)·resolution).")
      .def_static("from_numpy", &map_from_numpy, py::arg("occupancy"), py::arg("resolution"),
                  py::arg("origin") = py::none(), py::arg("unknown") = "occupied",
                  "A map from voxel states, shape (nx, ny, nz): 0 free, 1 occupied, 2 unknown "
                  "(bool arrays: True occupied). `origin` is the grid's minimum corner (default "
                  "0, 0, 0); `unknown` says how unknown voxels count for the distance field and "
                  "the planners. The states are copied.")
      .def_property_readonly(
          "shape",
          [](const Map& self) {
            const auto& s = self.grid().size();
            return py::make_tuple(s.x(), s.y(), s.z());
          },
          "Voxels along x, y, z: (nx, ny, nz).")
      .def_property_readonly(
          "resolution", [](const Map& self) { return self.grid().resolution(); },
          "Voxel edge length (m).")
      .def_property_readonly(
          "origin",
          [](const Map& self) {
            const auto& o = self.grid().origin();
            return py::make_tuple(o.x(), o.y(), o.z());
          },
          "World position of the grid's minimum corner (m).")
      .def_property_readonly(
          "bounds",
          [](const Map& self) {
            const Eigen::Vector3d lo = self.grid().bounds_min();
            const Eigen::Vector3d hi = self.grid().bounds_max();
            return py::make_tuple(py::make_tuple(lo.x(), lo.y(), lo.z()),
                                  py::make_tuple(hi.x(), hi.y(), hi.z()));
          },
          "((xmin, ymin, zmin), (xmax, ymax, zmax)) of the grid (m).")
      .def_property_readonly(
          "unknown", [](const Map& self) { return policy_name(self.field().policy()); },
          "How unknown voxels count: 'occupied' or 'free'.")
      .def_property_readonly(
          "format", [](const Map& self) { return self.format(); },
          "The file format the map was read from ('numpy' for Map.from_numpy).")
      .def_property_readonly(
          "source", [](const Map& self) { return self.source(); }, "The file it was read from.")
      .def_property_readonly(
          "counts",
          [](const Map& self) {
            const map::VoxelCounts c = self.grid().counts();
            py::dict d;
            d["free"] = c.free;
            d["occupied"] = c.occupied;
            d["unknown"] = c.unknown;
            return d;
          },
          "Voxels per state: {'free': n, 'occupied': n, 'unknown': n}.")
      .def(
          "occupancy",
          [](py::object self) {
            const Map& map = self.cast<const Map&>();
            static_assert(sizeof(map::VoxelState) == 1);
            return voxel_view(map.grid(),
                              reinterpret_cast<const std::uint8_t*>(map.grid().states().data()),
                              self);
          },
          "Voxel states as a read-only uint8 view of shape (nx, ny, nz), no copy: 0 free, "
          "1 occupied, 2 unknown. It keeps the Map alive.")
      .def(
          "clearance",
          [](py::object self) {
            const Map& map = self.cast<const Map&>();
            return voxel_view(map.grid(), map.field().centre_clearances().data(), self);
          },
          "Distance (m) from each voxel centre to the nearest blocked voxel cube, as a read-only "
          "float32 view of shape (nx, ny, nz), no copy (inf where nothing is blocked; 0 in blocked "
          "voxels). It keeps the Map alive.")
      .def("clearance_at", &clearance_at, py::arg("points"),
           "Clearance (m) at world points, an (N, 3) array → (N,) float64: a lower bound on the "
           "distance to blocked space, at most √3/2 voxel below it (NaN for non-finite points). "
           "One point (3,) → a float.")
      .def(
          "index_of",
          [](const Map& self, const py::object& point) {
            const map::Index3 v = self.grid().index_of(to_point(point, "point"));
            return py::make_tuple(v.x(), v.y(), v.z());
          },
          py::arg("point"),
          "The voxel (i, j, k) whose cube contains a world point (may lie outside the grid).")
      .def(
          "centre",
          [](const Map& self, int i, int j, int k) {
            const Eigen::Vector3d c = self.grid().centre(map::Index3(i, j, k));
            return py::make_tuple(c.x(), c.y(), c.z());
          },
          py::arg("i"), py::arg("j"), py::arg("k"), "World centre of voxel (i, j, k).")
      .def_property_readonly("_cached_planners", &Map::cached_planners)
      .def(
          "_hold_planner",
          [](Map& self, const std::string& name) {
            return std::make_unique<PlannerHold>(self.lease_planner(name, {}));
          },
          py::arg("planner"), py::keep_alive<0, 1>(),
          "Test aid: borrows a planner from the map's pool (as another thread planning would) "
          "until release(); release from the same thread.")
      .def("__repr__", [](const Map& self) {
        const auto& s = self.grid().size();
        return "<mavnav.Map " + std::to_string(s.x()) + "x" + std::to_string(s.y()) + "x" +
               std::to_string(s.z()) + " voxels of " + std::to_string(self.grid().resolution()) +
               " m, unknown " + policy_name(self.field().policy()) + ", from " + self.source() +
               ">";
      });

  m.def("load_map", &load_map_binding, py::arg("path"), py::arg("unknown") = "occupied",
        py::arg("crop") = py::none(), py::arg("memory_limit_mb") = py::none(),
        "Loads an OctoMap (.bt, .ot) or Moving AI (.3dmap) map — the format is recognised from "
        "the content — and computes its distance field with unknown space 'occupied' (default) or "
        "'free'. `crop` = (x0, y0, z0, x1, y1, z1) keeps the voxels touching that box; "
        "`memory_limit_mb` caps the dense grid (default 4096). Raises BadInput, IoError or "
        "ResourceLimit with the library's message.");
}

}  // namespace mavnav::python
