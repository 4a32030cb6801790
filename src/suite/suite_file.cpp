// Suite files: YAML → Suite, with every problem reported as "file: where: what".
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "mavnav/core/error.hpp"
#include "mavnav/plan/scenario.hpp"
#include "mavnav/sim/mission.hpp"
#include "mavnav/suite/suite.hpp"

namespace mavnav::suite {
namespace {

namespace fs = std::filesystem;

class Parser {
 public:
  Parser(std::string file_name, fs::path base_dir, const LoadOptions& options)
      : file_(std::move(file_name)), base_(std::move(base_dir)), options_(options) {}

  Suite parse(const std::string& text) {
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      fail("", std::string("not valid YAML: ") + e.what());
    }
    if (!root.IsMap()) fail("", "expected a mapping with keys suite, maps, planners");
    check_keys(root, "",
               {"suite", "data_root", "repetitions", "radius", "unknown", "snap", "planners",
                "maps", "description", "deterministic"});
    Suite suite;
    suite.file = file_;
    suite.name = root["suite"] ? text_of(root["suite"], "suite") : fs::path(file_).stem().string();
    data_root_ = base_;
    if (root["data_root"]) data_root_ = base_ / text_of(root["data_root"], "data_root");
    if (options_.data_root) data_root_ = *options_.data_root;
    if (root["repetitions"]) {
      suite.repetitions = integer(root["repetitions"], "repetitions", 1, 1000);
    }
    suite.deterministic =
        options_.deterministic ||
        (root["deterministic"] && boolean(root["deterministic"], "deterministic"));
    if (suite.deterministic) {
      suite.notes.push_back(
          "deterministic: time budgets are a 600 s backstop, counted budgets "
          "(max_expansions) end the searches");
    }
    defaults_.radius_m = root["radius"] ? non_negative(root["radius"], "radius") : 0.5;
    if (root["unknown"]) defaults_.unknown = policy(root["unknown"], "unknown");
    if (root["snap"]) defaults_.snap_distance_m = non_negative(root["snap"], "snap");

    const YAML::Node planners = root["planners"];
    if (!planners || !planners.IsSequence() || planners.size() == 0) {
      fail("planners", "expected a non-empty list of planners");
    }
    const std::vector<std::string> registry = plan::planner_names();
    std::set<std::string> labels;
    for (std::size_t i = 0; i < planners.size(); ++i) {
      const std::string where = "planners[" + std::to_string(i) + "]";
      PlannerSpec spec = planner(planners[i], where);
      if (std::find(registry.begin(), registry.end(), spec.name) == registry.end()) {
        if (spec.optional) {
          suite.notes.push_back("planner '" + spec.name + "' is not in this build: skipped");
          continue;
        }
        std::string names;
        for (const auto& n : registry) names += (names.empty() ? "" : ", ") + n;
        fail(where, "unknown planner '" + spec.name + "' (this build has " + names + ")");
      }
      if (suite.deterministic) make_deterministic(spec, where);
      check_parameters(spec, where);
      if (!labels.insert(spec.label).second) {
        fail(where, "label '" + spec.label + "' used twice (give one a `label:`)");
      }
      suite.planners.push_back(std::move(spec));
    }
    if (suite.planners.empty()) fail("planners", "none of the planners is in this build");

    const YAML::Node maps = root["maps"];
    if (!maps || !maps.IsSequence() || maps.size() == 0) {
      fail("maps", "expected a non-empty list of maps");
    }
    std::set<std::string> names;
    for (std::size_t i = 0; i < maps.size(); ++i) {
      const std::string where = "maps[" + std::to_string(i) + "]";
      MapSpec m = map_entry(maps[i], where);
      if (!names.insert(m.name).second) fail(where, "map name '" + m.name + "' used twice");
      if (!m.available) suite.notes.push_back("map '" + m.name + "' skipped: " + m.missing_note);
      suite.maps.push_back(std::move(m));
    }
    return suite;
  }

 private:
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw Error(ErrorKind::kBadInput,
                "suite " + file_ + ": " + (where.empty() ? "" : where + ": ") + what);
  }

  void check_keys(const YAML::Node& node, const std::string& where,
                  const std::set<std::string>& known) const {
    for (const auto& item : node) {
      if (!item.first.IsScalar()) fail(where, "a key must be a plain name, not a list or mapping");
      const std::string key = item.first.Scalar();
      if (!known.contains(key)) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        fail(where, "unknown key '" + key + "' (expected " + list + ")");
      }
    }
  }

  std::string text_of(const YAML::Node& node, const std::string& where) const {
    if (!node.IsScalar()) fail(where, "expected a single value");
    return node.Scalar();
  }

  double number(const YAML::Node& node, const std::string& where) const {
    const std::string text = node.IsScalar() ? node.Scalar() : std::string();
    double value = 0.0;
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, value);
    if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) {
      fail(where, "expected a finite number, got '" + text + "'");
    }
    return value;
  }

  // Distances in metres: ≥ 0 and at most `high` (a radius of kilometres is a typo).
  double non_negative(const YAML::Node& node, const std::string& where,
                      double high = 1000.0) const {
    const double v = number(node, where);
    if (v < 0.0) fail(where, "must be >= 0, got " + node.Scalar());
    if (v > high) fail(where, "must be at most " + std::to_string(high) + ", got " + node.Scalar());
    return v;
  }

  double positive(const YAML::Node& node, const std::string& where) const {
    const double v = number(node, where);
    if (v <= 0.0) fail(where, "must be > 0, got " + node.Scalar());
    return v;
  }

  std::int64_t integer(const YAML::Node& node, const std::string& where, std::int64_t lo,
                       std::int64_t hi) const {
    const std::string text = node.IsScalar() ? node.Scalar() : std::string();
    std::int64_t value = 0;
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, value);
    if (text.empty() || ec != std::errc() || ptr != end) {
      fail(where, "expected an integer, got '" + text + "'");
    }
    if (value < lo || value > hi) {
      fail(where,
           "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + text);
    }
    return value;
  }

  bool boolean(const YAML::Node& node, const std::string& where) const {
    const std::string t = text_of(node, where);
    if (t == "true" || t == "yes") return true;
    if (t == "false" || t == "no") return false;
    fail(where, "expected true or false, got '" + t + "'");
  }

  map::UnknownPolicy policy(const YAML::Node& node, const std::string& where) const {
    const std::string t = text_of(node, where);
    if (t == "occupied") return map::UnknownPolicy::kOccupied;
    if (t == "free") return map::UnknownPolicy::kFree;
    fail(where, "expected occupied or free, got '" + t + "'");
  }

  std::vector<double> numbers(const YAML::Node& node, const std::string& where,
                              std::size_t count) const {
    if (!node.IsSequence() || node.size() != count) {
      fail(where, "expected a list of " + std::to_string(count) + " numbers");
    }
    std::vector<double> v;
    for (std::size_t i = 0; i < count; ++i) {
      v.push_back(number(node[i], where + "[" + std::to_string(i) + "]"));
    }
    return v;
  }

  fs::path data_path(const std::string& relative) const {
    const fs::path p(relative);
    return p.is_absolute() ? p : data_root_ / p;
  }

  PlannerSpec planner(const YAML::Node& node, const std::string& where) const {
    PlannerSpec spec;
    if (node.IsScalar()) {
      spec.name = node.Scalar();
      spec.label = spec.name;
      return spec;
    }
    if (!node.IsMap()) fail(where, "expected a planner name or a mapping");
    check_keys(node, where,
               {"planner", "label", "params", "time_ms", "max_expansions", "simplify",
                "also_refine", "optional"});
    if (!node["planner"]) fail(where, "missing key 'planner'");
    spec.name = text_of(node["planner"], where + ".planner");
    if (node["time_ms"]) spec.budget.time_ms = positive(node["time_ms"], where + ".time_ms");
    if (node["max_expansions"]) {
      spec.budget.max_expansions = integer(node["max_expansions"], where + ".max_expansions", 1,
                                           std::numeric_limits<std::int64_t>::max());
    }
    if (node["simplify"]) {
      const std::string s = text_of(node["simplify"], where + ".simplify");
      if (!path::parse_simplification(s, spec.simplify)) {
        fail(where + ".simplify", "expected none, collinear, shortcut or taut, got '" + s + "'");
      }
    }
    if (const YAML::Node also = node["also_refine"]) {
      if (!also.IsSequence()) fail(where + ".also_refine", "expected a list of planner names");
      const std::vector<std::string> known = plan::planner_names();
      for (std::size_t k = 0; k < also.size(); ++k) {
        const std::string name =
            text_of(also[k], where + ".also_refine[" + std::to_string(k) + "]");
        if (std::find(known.begin(), known.end(), name) == known.end()) {
          fail(where + ".also_refine", "unknown planner '" + name + "'");
        }
        spec.also_refine.push_back(name);
      }
    }
    if (node["optional"]) spec.optional = boolean(node["optional"], where + ".optional");
    if (const YAML::Node params = node["params"]) {
      if (!params.IsMap()) fail(where + ".params", "expected a mapping of name: number");
      for (const auto& item : params) {
        const std::string key = item.first.Scalar();
        spec.params[key] = number(item.second, where + ".params." + key);
      }
    }
    spec.label = spec.name;
    for (const std::string& name : spec.also_refine) spec.label += "|" + name;
    if (spec.simplify != path::Simplification::kNone) {
      spec.label += std::string("+") + path::to_string(spec.simplify);
    }
    if (node["label"]) spec.label = text_of(node["label"], where + ".label");
    return spec;
  }

  // Deterministic mode: counted budgets decide, the time budget is only a backstop, and the
  // samplers (whose only other limit is time) must bring a sample budget.
  void make_deterministic(PlannerSpec& spec, const std::string& where) const {
    if (spec.name.starts_with("ompl-") &&
        spec.budget.max_expansions == std::numeric_limits<std::int64_t>::max()) {
      fail(where, "deterministic: the sampler '" + spec.name +
                      "' needs max_expansions (a sample budget) instead of a time limit");
    }
    spec.budget.time_ms = kDeterministicBackstopMs;
    if (spec.name == "ompl-rrtconnect" && !spec.params.contains("simplify_ms")) {
      spec.params["simplify_ms"] = std::numeric_limits<double>::infinity();  // ≤ 5 rounds anyway
    }
  }

  // make_planner names the parameters a planner does not take; it allocates its workspace only
  // on the first query, so a tiny field is enough to ask.
  void check_parameters(const PlannerSpec& spec, const std::string& where) const {
    if (spec.params.empty()) return;
    static const map::VoxelGrid tiny(map::Index3(4, 4, 4), 1.0, Eigen::Vector3d::Zero(),
                                     map::VoxelState::kFree);
    static const map::DistanceField tiny_field(tiny, map::UnknownPolicy::kOccupied);
    try {
      (void)plan::make_planner(spec.name, tiny_field, spec.params);
    } catch (const Error& e) {
      fail(where + ".params", e.what());
    }
  }

  MapSpec map_entry(const YAML::Node& node, const std::string& where) const {
    if (!node.IsMap()) fail(where, "expected a mapping");
    check_keys(node, where,
               {"name", "file", "generate", "crop", "radius", "unknown", "snap", "optional",
                "memory_limit_mb", "queries"});
    MapSpec m;
    m.radius_m = defaults_.radius_m;
    m.unknown = defaults_.unknown;
    m.snap_distance_m = defaults_.snap_distance_m;
    if (!node["name"]) fail(where, "missing key 'name'");
    m.name = text_of(node["name"], where + ".name");
    const std::string at = where + " (" + m.name + ")";
    if (node["radius"]) m.radius_m = non_negative(node["radius"], at + ".radius");
    if (node["unknown"]) m.unknown = policy(node["unknown"], at + ".unknown");
    if (node["snap"]) m.snap_distance_m = non_negative(node["snap"], at + ".snap");
    if (node["optional"]) m.optional = boolean(node["optional"], at + ".optional");
    if (node["memory_limit_mb"]) {
      m.memory_limit_bytes = static_cast<std::int64_t>(
          positive(node["memory_limit_mb"], at + ".memory_limit_mb") * double(1 << 20));
    }
    if (node["crop"]) {
      const auto v = numbers(node["crop"], at + ".crop", 6);
      const Eigen::AlignedBox3d box(Eigen::Vector3d(v[0], v[1], v[2]),
                                    Eigen::Vector3d(v[3], v[4], v[5]));
      if (box.isEmpty()) fail(at + ".crop", "min must not exceed max on any axis");
      m.crop = box;
    }
    if (node["file"] && node["generate"]) fail(at, "give either 'file' or 'generate', not both");
    if (node["file"]) {
      m.file = data_path(text_of(node["file"], at + ".file"));
      require_file(m, m.file, at + ".file");
    } else if (const YAML::Node g = node["generate"]) {
      if (!g.IsMap()) fail(at + ".generate", "expected a mapping with kind, seed, resolution");
      check_keys(g, at + ".generate", {"kind", "seed", "resolution"});
      map::GenerateOptions options;
      if (!g["kind"]) fail(at + ".generate", "missing key 'kind'");
      const std::string kind = text_of(g["kind"], at + ".generate.kind");
      const auto parsed = map::parse_map_kind(kind);
      if (!parsed) fail(at + ".generate.kind", "unknown map kind '" + kind + "'");
      options.kind = *parsed;
      if (g["seed"]) {
        options.seed = static_cast<std::uint64_t>(
            integer(g["seed"], at + ".generate.seed", 0, std::numeric_limits<std::int64_t>::max()));
      }
      if (g["resolution"]) {
        options.resolution = positive(g["resolution"], at + ".generate.resolution");
      }
      m.generate = options;
    } else {
      fail(at, "needs 'file' or 'generate'");
    }
    const YAML::Node queries = node["queries"];
    if (!queries || !queries.IsSequence() || queries.size() == 0) {
      fail(at + ".queries", "expected a non-empty list of query sets");
    }
    for (std::size_t i = 0; i < queries.size(); ++i) {
      query_set(queries[i], at + ".queries[" + std::to_string(i) + "]", m);
    }
    return m;
  }

  // A missing file is an error, unless the map is optional: then the map is skipped.
  bool require_file(MapSpec& m, const fs::path& file, const std::string& where) const {
    if (fs::exists(file)) return true;
    if (!m.optional) {
      fail(where, "file not found: " + file.string() +
                      " (mark the map `optional: true` to skip it when absent)");
    }
    if (m.available) {
      m.available = false;
      m.missing_note = "file not found: " + file.string();
    }
    return false;
  }

  void query_set(const YAML::Node& node, const std::string& where, MapSpec& m) const {
    if (!node.IsMap() || node.size() != 1) {
      fail(where, "expected one of pairs, random, scen, task, waypoints, forest_csv");
    }
    const std::string kind = node.begin()->first.Scalar();
    const YAML::Node body = node.begin()->second;
    const std::string at = where + "." + kind;
    if (kind == "pairs") {
      if (!body.IsSequence() || body.size() == 0) {
        fail(at, "expected a list of [sx, sy, sz, gx, gy, gz]");
      }
      for (std::size_t i = 0; i < body.size(); ++i) {
        const auto v = numbers(body[i], at + "[" + std::to_string(i) + "]", 6);
        m.queries.push_back({{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, "pairs"});
      }
    } else if (kind == "random") {
      if (!body.IsMap()) fail(at, "expected a mapping with count, seed, min_distance_m");
      check_keys(body, at, {"count", "seed", "min_distance_m"});
      RandomDraw draw;
      if (!body["count"]) fail(at, "missing key 'count'");
      draw.count = static_cast<int>(integer(body["count"], at + ".count", 1, 1'000'000));
      if (body["seed"]) {
        draw.seed = static_cast<std::uint64_t>(
            integer(body["seed"], at + ".seed", 0, std::numeric_limits<std::int64_t>::max()));
      }
      if (body["min_distance_m"]) {
        draw.min_distance_m = non_negative(body["min_distance_m"], at + ".min_distance_m");
      }
      m.random.push_back(draw);
    } else if (kind == "scen") {
      if (!body.IsMap()) fail(at, "expected a mapping with file and count");
      check_keys(body, at, {"file", "count"});
      if (!body["file"]) fail(at, "missing key 'file'");
      const fs::path file = data_path(text_of(body["file"], at + ".file"));
      const int count =
          body["count"] ? static_cast<int>(integer(body["count"], at + ".count", 1, 1'000'000)) : 0;
      if (!require_file(m, file, at + ".file")) return;
      plan::ScenarioFile scen;
      try {
        scen = plan::load_movingai_scenarios(file);
      } catch (const Error& e) {
        fail(at, e.what());
      }
      const std::size_t n = scen.scenarios.size();
      const std::size_t take = count > 0 ? std::min<std::size_t>(count, n) : n;
      // Evenly spaced over the file, so the sample spans all its difficulty levels.
      for (std::size_t i = 0; i < take; ++i) {
        const plan::Scenario& s = scen.scenarios[i * n / take];
        m.queries.push_back({s.start, s.goal, "scen:" + std::to_string(i * n / take)});
      }
    } else if (kind == "task") {
      const std::string name = text_of(body, at);
      sim::Mission mission;
      try {
        mission = sim::make_task(name);
      } catch (const Error& e) {
        fail(at, e.what());
      }
      // A resting start is on the ground: the legs begin where the take-off ends.
      Eigen::Vector3d from = mission.start_position;
      if (mission.start_on_ground) from.z() += mission.takeoff_height_m;
      for (std::size_t i = 0; i < mission.waypoints.size(); ++i) {
        const Eigen::Vector3d to = mission.waypoints[i].position;
        m.queries.push_back({from, to, "task:" + name + ":" + std::to_string(i + 1)});
        from = to;
      }
    } else if (kind == "waypoints") {
      // One waypoint per line, its last three numbers x, y, z; a leg between consecutive lines.
      const fs::path file = data_path(text_of(body, at));
      if (!require_file(m, file, at)) return;
      std::ifstream in(file);
      if (!in) fail(at, "cannot read " + file.string());
      std::vector<Eigen::Vector3d> points;
      std::string line;
      int number_of_line = 0;
      while (std::getline(in, line)) {
        ++number_of_line;
        if (line.empty() || line[0] == '#') continue;
        std::replace(line.begin(), line.end(), ',', ' ');
        std::istringstream s(line);
        std::vector<double> v;
        double x = 0.0;
        while (s >> x) v.push_back(x);
        if (v.size() < 3 || !s.eof()) {
          fail(at, file.string() + ":" + std::to_string(number_of_line) +
                       ": expected at least three numbers");
        }
        points.emplace_back(v[v.size() - 3], v[v.size() - 2], v[v.size() - 1]);
      }
      for (std::size_t i = 1; i < points.size(); ++i) {
        if (points[i] == points[i - 1]) continue;
        m.queries.push_back({points[i - 1], points[i], "waypoints:" + std::to_string(i)});
      }
      if (points.size() < 2) fail(at, file.string() + ": needs at least two waypoints");
    } else if (kind == "forest_csv") {
      // ETH forest_gen start_and_end.csv: trial,map_id,start_x,start_y,start_z,end_x,end_y,end_z.
      if (!body.IsMap()) fail(at, "expected a mapping with file, map_id and count");
      check_keys(body, at, {"file", "map_id", "count"});
      if (!body["file"]) fail(at, "missing key 'file'");
      const fs::path file = data_path(text_of(body["file"], at + ".file"));
      const std::int64_t map_id =
          body["map_id"] ? integer(body["map_id"], at + ".map_id", 0, 1'000'000) : 0;
      const std::int64_t count =
          body["count"] ? integer(body["count"], at + ".count", 1, 1'000'000) : 1'000'000;
      if (!require_file(m, file, at + ".file")) return;
      std::ifstream in(file);
      if (!in) fail(at, "cannot read " + file.string());
      std::string line;
      int number_of_line = 0;
      std::int64_t taken = 0;
      while (std::getline(in, line) && taken < count) {
        ++number_of_line;
        if (line.empty() || line[0] == '#') continue;
        std::replace(line.begin(), line.end(), ',', ' ');
        std::istringstream s(line);
        double v[8];
        for (double& x : v) s >> x;
        if (!s || !std::all_of(v, v + 8, [](double x) { return std::isfinite(x); })) {
          fail(at, file.string() + ":" + std::to_string(number_of_line) +
                       ": expected 8 numbers (trial,map_id,start xyz,end xyz)");
        }
        if (static_cast<std::int64_t>(v[1]) != map_id) continue;
        m.queries.push_back({{v[2], v[3], v[4]},
                             {v[5], v[6], v[7]},
                             "forest:" + std::to_string(static_cast<long>(v[0]))});
        ++taken;
      }
      if (taken == 0 && m.available) {
        fail(at, file.string() + ": no rows with map_id " + std::to_string(map_id));
      }
    } else {
      fail(where, "unknown query set '" + kind +
                      "' (expected pairs, random, scen, task, waypoints or forest_csv)");
    }
  }

  struct Defaults {
    double radius_m = 0.5;
    map::UnknownPolicy unknown = map::UnknownPolicy::kOccupied;
    double snap_distance_m = 0.0;
  };

  std::string file_;
  fs::path base_;
  const LoadOptions& options_;
  fs::path data_root_;
  Defaults defaults_;
};

}  // namespace

Suite parse_suite(const std::string& yaml, const std::filesystem::path& base_dir,
                  const std::string& file_name, const LoadOptions& options) {
  try {
    return Parser(file_name, base_dir, options).parse(yaml);
  } catch (const YAML::Exception& e) {  // anything the parser's checks did not anticipate
    throw Error(ErrorKind::kBadInput, "suite " + file_name + ": " + e.what());
  }
}

Suite load_suite(const std::filesystem::path& file, const LoadOptions& options) {
  std::ifstream in(file);
  if (!in) throw Error(ErrorKind::kIo, "suite " + file.string() + ": cannot open the file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_suite(text.str(), file.parent_path(), file.string(), options);
}

}  // namespace mavnav::suite
