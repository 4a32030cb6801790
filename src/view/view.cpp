#include "mavnav/view/view.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "mavnav/core/error.hpp"
#include "mavnav/core/text.hpp"

namespace mavnav::view {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the page decodes typed arrays as little-endian");

using Cube = std::array<std::uint16_t, 3>;
constexpr int kMaxLevel = 1 << 15;

std::string read_file(const std::filesystem::path& path, const std::string& hint) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::kIo, path.string() + ": cannot open viewer asset" + hint);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string base64(const void* data, std::size_t size) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* bytes = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const std::uint32_t v = (bytes[i] << 16) | (bytes[i + 1] << 8) | bytes[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < size) {
    std::uint32_t v = bytes[i] << 16;
    if (i + 1 < size) v |= bytes[i + 1] << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < size ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

template <typename T>
std::string base64(const std::vector<T>& values) {
  return base64(values.data(), values.size() * sizeof(T));
}

// JSON is inlined in <script> elements, whose text ends at the first "</": JSON allows "<\/"
// inside strings, and "</" cannot occur outside them.
std::string script_safe(std::string json) {
  std::string out;
  out.reserve(json.size());
  for (std::size_t i = 0; i < json.size(); ++i) {
    out += json[i];
    if (json[i] == '<' && i + 1 < json.size() && json[i + 1] == '/') out += '\\';
  }
  return out;
}

void check_finite(const Eigen::Vector3d& p, const char* what) {
  if (!p.allFinite()) throw Error(ErrorKind::kBadInput, std::string("view: non-finite ") + what);
}

// Indices of `count` rows thinned to at most `limit` by a constant stride, always keeping the last.
std::vector<std::size_t> thinned(std::size_t count, std::size_t limit) {
  std::vector<std::size_t> keep;
  if (count == 0) return keep;
  const std::size_t stride =
      limit == 0 ? count : std::max<std::size_t>(1, (count + limit - 1) / limit);
  for (std::size_t i = 0; i < count; i += stride) keep.push_back(i);
  if (keep.back() != count - 1) keep.push_back(count - 1);
  return keep;
}

void push3(std::vector<float>& out, const Eigen::Vector3d& v) {
  out.push_back(static_cast<float>(v.x()));
  out.push_back(static_cast<float>(v.y()));
  out.push_back(static_cast<float>(v.z()));
}

// Fills `cubes` and returns true, or returns false as soon as more than `budget` are found.
bool collect_cubes(const map::VoxelGrid& grid, map::VoxelState state, int level, bool hide_interior,
                   std::size_t budget, std::vector<Cube>& cubes) {
  cubes.clear();
  const map::Index3& fine = grid.size();
  const map::Index3 coarse = (fine.array() + (level - 1)) / level;
  if (coarse.maxCoeff() > 65535) return false;
  const std::int64_t nx = coarse.x(), ny = coarse.y(), nz = coarse.z();
  std::vector<std::uint8_t> filled(static_cast<std::size_t>(nx * ny * nz), 0);
  const auto states = grid.states();
  std::int64_t linear = 0;
  for (int z = 0; z < fine.z(); ++z) {
    for (int y = 0; y < fine.y(); ++y) {
      for (int x = 0; x < fine.x(); ++x, ++linear) {
        if (states[static_cast<std::size_t>(linear)] == state)
          filled[static_cast<std::size_t>(((z / level) * ny + y / level) * nx + x / level)] = 1;
      }
    }
  }
  const auto is_filled = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
    if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz) return false;
    return filled[static_cast<std::size_t>((z * ny + y) * nx + x)] != 0;
  };
  for (std::int64_t z = 0; z < nz; ++z) {
    for (std::int64_t y = 0; y < ny; ++y) {
      for (std::int64_t x = 0; x < nx; ++x) {
        if (!filled[static_cast<std::size_t>((z * ny + y) * nx + x)]) continue;
        if (hide_interior && is_filled(x - 1, y, z) && is_filled(x + 1, y, z) &&
            is_filled(x, y - 1, z) && is_filled(x, y + 1, z) && is_filled(x, y, z - 1) &&
            is_filled(x, y, z + 1))
          continue;
        if (cubes.size() >= budget) return false;
        cubes.push_back({static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y),
                         static_cast<std::uint16_t>(z)});
      }
    }
  }
  return true;
}

nlohmann::json layer_json(const map::VoxelGrid& grid, map::VoxelState state, bool hide_interior,
                          std::size_t budget, VoxelLayerStats& stats) {
  std::vector<Cube> cubes;
  stats.level = choose_level(grid, state, hide_interior, budget, cubes);
  stats.instances = cubes.size();
  std::vector<std::uint16_t> flat;
  flat.reserve(cubes.size() * 3);
  for (const Cube& c : cubes) flat.insert(flat.end(), c.begin(), c.end());
  return {{"level", stats.level},
          {"cell", grid.resolution() * stats.level},
          {"count", cubes.size()},
          {"cubes", base64(flat)}};
}

// One pass over the template, so that a placeholder-like text inside a substituted value (a title,
// a script) is never substituted again.
std::string fill_template(const std::string& text,
                          const std::vector<std::pair<std::string, const std::string*>>& values) {
  std::string out;
  std::vector<bool> used(values.size(), false);
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t open = text.find("{{", at);
    if (open == std::string::npos) break;
    const std::size_t close = text.find("}}", open + 2);
    if (close == std::string::npos) break;
    const std::string key = text.substr(open + 2, close - open - 2);
    out.append(text, at, open - at);
    bool known = false;
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (values[i].first == key) {
        out += *values[i].second;
        used[i] = known = true;
      }
    }
    if (!known) out.append(text, open, close + 2 - open);
    at = close + 2;
  }
  out.append(text, std::min(at, text.size()), std::string::npos);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!used[i]) {
      throw Error(ErrorKind::kBadInput,
                  "viewer template: missing placeholder {{" + values[i].first + "}}");
    }
  }
  return out;
}

}  // namespace

ViewerAssets load_viewer_assets(const std::filesystem::path& viewer_dir) {
  ViewerAssets assets;
  assets.template_html = read_file(viewer_dir / "template.html", "");
  assets.viewer_js = read_file(viewer_dir / "viewer.js", "");
  const std::filesystem::path three = viewer_dir / "node_modules" / "three" / "build";
  const std::string hint = " (three.js is installed by `npm ci` in " + viewer_dir.string() + ")";
  assets.three_module_js = read_file(three / "three.module.js", hint);
  // From r171 on three.module.js imports the scene graph from three.core.js.
  if (assets.three_module_js.find("./three.core.js") != std::string::npos)
    assets.three_core_js = read_file(three / "three.core.js", hint);
  return assets;
}

std::vector<Cube> visible_cubes(const map::VoxelGrid& grid, map::VoxelState state, int level,
                                bool hide_interior) {
  if (level < 1 || level > kMaxLevel)
    throw Error(ErrorKind::kBadInput, "view: cube level must be in [1, 32768]");
  std::vector<Cube> cubes;
  if (!collect_cubes(grid, state, level, hide_interior,
                     static_cast<std::size_t>(grid.voxel_count()), cubes)) {
    throw Error(
        ErrorKind::kResourceLimit,
        "view: the grid has more than 65535 cubes on an axis at level " + std::to_string(level));
  }
  return cubes;
}

int choose_level(const map::VoxelGrid& grid, map::VoxelState state, bool hide_interior,
                 std::size_t budget, std::vector<Cube>& cubes) {
  for (int level = 1; level <= kMaxLevel; level *= 2)
    if (collect_cubes(grid, state, level, hide_interior, budget, cubes)) return level;
  throw Error(ErrorKind::kResourceLimit,
              "view: no cube level fits the budget of " + std::to_string(budget) + " instances");
}

ViewStats write_view_html(std::ostream& out, const map::VoxelGrid& grid, const ViewScene& scene,
                          const ViewerAssets& assets, const ViewOptions& options) {
  if (grid.empty()) throw Error(ErrorKind::kBadInput, "view: the map grid is empty");
  for (const auto& p : scene.path) check_finite(p, "path waypoint");
  if (!std::isfinite(scene.safety_radius_m) || scene.safety_radius_m < 0)
    throw Error(ErrorKind::kBadInput, "view: the safety radius must be finite and non-negative");
  ViewStats stats;
  nlohmann::json data;
  data["title"] = scene.title;
  data["resolution"] = grid.resolution();
  data["origin"] = {grid.origin().x(), grid.origin().y(), grid.origin().z()};
  data["bounds_min"] = {grid.bounds_min().x(), grid.bounds_min().y(), grid.bounds_min().z()};
  data["bounds_max"] = {grid.bounds_max().x(), grid.bounds_max().y(), grid.bounds_max().z()};
  data["occupied"] = layer_json(grid, map::VoxelState::kOccupied, options.hide_interior,
                                options.max_voxel_instances, stats.occupied);
  if (options.include_unknown) {
    data["unknown"] = layer_json(grid, map::VoxelState::kUnknown, options.hide_interior,
                                 options.max_unknown_instances, stats.unknown);
  }

  nlohmann::json path = nlohmann::json::array();
  for (const auto& p : scene.path) path.push_back({p.x(), p.y(), p.z()});
  data["path"] = path;
  data["radius"] = scene.safety_radius_m;
  stats.path_points = scene.path.size();

  if (!scene.trajectory.empty()) {
    std::vector<float> t, position, speed;
    for (const std::size_t i : thinned(scene.trajectory.size(), options.max_trajectory_samples)) {
      const TrajectorySample& s = scene.trajectory[i];
      check_finite(s.position, "trajectory position");
      t.push_back(static_cast<float>(s.t));
      push3(position, s.position);
      speed.push_back(static_cast<float>(s.velocity.norm()));
    }
    stats.trajectory_points = t.size();
    data["trajectory"] = {
        {"count", t.size()}, {"t", base64(t)}, {"p", base64(position)}, {"speed", base64(speed)}};
  }

  const FlightLog& log = scene.flight;
  if (!log.rows.empty()) {
    std::vector<float> t, position, setpoint, attitude, speed;
    for (const std::size_t i : thinned(log.rows.size(), options.max_flight_samples)) {
      const FlightLogRow& row = log.rows[i];
      check_finite(row.position, "flight position");
      t.push_back(static_cast<float>(row.t));
      push3(position, row.position);
      if (log.has_setpoint) push3(setpoint, row.setpoint);
      // three.js quaternions are (x, y, z, w).
      attitude.insert(attitude.end(),
                      {static_cast<float>(row.attitude.x()), static_cast<float>(row.attitude.y()),
                       static_cast<float>(row.attitude.z()), static_cast<float>(row.attitude.w())});
      speed.push_back(static_cast<float>(log.has_velocity ? row.velocity.norm()
                                         : i > 0 && row.t > log.rows[i - 1].t
                                             ? (row.position - log.rows[i - 1].position).norm() /
                                                   (row.t - log.rows[i - 1].t)
                                             : 0.0));
    }
    stats.flight_points = t.size();
    data["flight"] = {{"count", t.size()},
                      {"t", base64(t)},
                      {"p", base64(position)},
                      {"q", base64(attitude)},
                      {"speed", base64(speed)},
                      {"sp", log.has_setpoint ? nlohmann::json(base64(setpoint)) : nullptr}};
  }
  nlohmann::json metrics = nlohmann::json::array();
  for (const auto& [label, value] : scene.metrics) metrics.push_back({label, value});
  data["metrics"] = metrics;

  if (assets.viewer_js.find("</script") != std::string::npos)
    throw Error(ErrorKind::kBadInput, "viewer.js must not contain \"</script\"");
  const std::string title = xml_escape(scene.title);
  const std::string scene_data = script_safe(data.dump());
  const std::string three_core = script_safe(nlohmann::json(assets.three_core_js).dump());
  const std::string three_module = script_safe(nlohmann::json(assets.three_module_js).dump());
  const std::string page = fill_template(assets.template_html, {{"TITLE", &title},
                                                                {"SCENE_DATA", &scene_data},
                                                                {"THREE_CORE", &three_core},
                                                                {"THREE_MODULE", &three_module},
                                                                {"VIEWER_JS", &assets.viewer_js}});
  out.write(page.data(), static_cast<std::streamsize>(page.size()));
  if (!out) throw Error(ErrorKind::kIo, "view: writing the page failed");
  stats.bytes = page.size();
  return stats;
}

ViewStats write_view_file(const std::filesystem::path& html_path, const map::VoxelGrid& grid,
                          const ViewScene& scene, const std::filesystem::path& viewer_dir,
                          const ViewOptions& options) {
  const ViewerAssets assets = load_viewer_assets(viewer_dir);
  std::ofstream out(html_path, std::ios::binary);
  if (!out) throw Error(ErrorKind::kIo, html_path.string() + ": cannot open for writing");
  ViewStats stats = write_view_html(out, grid, scene, assets, options);
  out.close();
  if (!out) throw Error(ErrorKind::kIo, html_path.string() + ": write failed");
  return stats;
}

std::vector<Metric> plan_metrics(const PlanRecord& plan) {
  return plan.metrics;
}

std::vector<Metric> trajectory_metrics(const std::vector<TrajectorySample>& trajectory) {
  if (trajectory.empty()) return {};
  double max_speed = 0.0, length = 0.0;
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    max_speed = std::max(max_speed, trajectory[i].velocity.norm());
    if (i > 0) length += (trajectory[i].position - trajectory[i - 1].position).norm();
  }
  return {
      {"trajectory duration", format_number(trajectory.back().t - trajectory.front().t, 2, " s")},
      {"trajectory length", format_number(length, 2, " m")},
      {"trajectory max speed", format_number(max_speed, 2, " m/s")}};
}

std::vector<Metric> flight_metrics(const FlightSummary& s) {
  return {{"flight duration", format_number(s.duration_s, 2, " s")},
          {"flown length", format_number(s.track_length_m, 2, " m")},
          {"max speed", format_number(s.max_speed_m_s, 2, " m/s")},
          {"max tracking error", format_number(s.max_position_error_m, 3, " m")},
          {"rms tracking error", format_number(s.rms_position_error_m, 3, " m")},
          {"final error", format_number(s.final_position_error_m, 3, " m")},
          {"max estimate error", format_number(s.max_estimate_error_m, 3, " m")},
          {"rotor energy", format_number(s.energy_j, 0, " J")}};
}

}  // namespace mavnav::view
