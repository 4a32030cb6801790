// `mavnav info MAP`: what a map holds, and the state and clearance at a point.
#include <iomanip>
#include <iostream>

#include "common.hpp"
#include "mavnav/map/distance_field.hpp"

namespace mavnav::cli {
namespace {

nlohmann::json vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

}  // namespace

Runner add_info_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Summarise a map: format, size, bounds, voxel counts");
  struct Args {
    MapArguments map;
    bool json = false;
    std::string at;
    std::string unknown = "occupied";
  };
  auto args = std::make_shared<Args>();
  args->map.add_to(*cmd);
  cmd->add_flag("--json", args->json, "One JSON document on stdout");
  cmd->add_option("--at", args->at, "Report voxel, state and clearance at X,Y,Z (world, m)");
  cmd->add_option("--unknown", args->unknown, "Unknown space counts as: occupied|free")
      ->capture_default_str();
  return [args] {
    const map::UnknownPolicy policy = parse_unknown_policy(args->unknown);
    std::optional<Eigen::Vector3d> at;
    if (!args->at.empty()) at = parse_point(args->at, "--at");
    auto start = std::chrono::steady_clock::now();
    const map::LoadedMap loaded = map::load_map(args->map.path, args->map.options());
    const double load_ms = milliseconds_since(start);
    const map::VoxelGrid& grid = loaded.grid;
    start = std::chrono::steady_clock::now();
    const map::DistanceField field(grid, policy);
    const double field_ms = milliseconds_since(start);
    const map::VoxelCounts counts = grid.counts();

    nlohmann::json out;
    out["map"] = args->map.path;
    out["format"] = map::to_string(loaded.format);
    out["resolution"] = grid.resolution();
    out["size"] = {grid.size().x(), grid.size().y(), grid.size().z()};
    out["bounds_min"] = vec(grid.bounds_min());
    out["bounds_max"] = vec(grid.bounds_max());
    out["free"] = counts.free;
    out["occupied"] = counts.occupied;
    out["unknown"] = counts.unknown;
    out["unknown_policy"] = map::to_string(policy);
    out["load_ms"] = load_ms;
    out["field_ms"] = field_ms;
    if (at) {
      const map::Index3 v = grid.index_of(*at);
      const bool inside = grid.contains(v);
      out["at"] = vec(*at);
      out["index"] = {v.x(), v.y(), v.z()};
      out["inside_map"] = inside;
      out["state"] = inside ? map::to_string(grid.state(v)) : "outside";
      out["clearance_m"] = finite_or_null(field.clearance(*at));
    }
    if (args->json) {
      print_json(out);
      return int{kOk};
    }
    std::cout << std::fixed << std::setprecision(3);
    std::cout << "map         " << args->map.path << " (" << map::to_string(loaded.format) << ")\n"
              << "resolution  " << grid.resolution() << " m\n"
              << "size        " << grid.size().x() << " x " << grid.size().y() << " x "
              << grid.size().z() << " voxels\n"
              << "bounds      [" << grid.bounds_min().transpose() << "] .. ["
              << grid.bounds_max().transpose() << "] m\n"
              << "voxels      " << counts.free << " free, " << counts.occupied << " occupied, "
              << counts.unknown << " unknown\n"
              << "timing      load " << load_ms << " ms, distance field " << field_ms
              << " ms (unknown = " << map::to_string(policy) << ")\n";
    if (at) {
      std::cout << "at          [" << at->transpose() << "]: voxel " << out["index"].dump() << ", "
                << out["state"].get<std::string>() << ", clearance " << field.clearance(*at)
                << " m\n";
    }
    return int{kOk};
  };
}

}  // namespace mavnav::cli
