// Suite results: aggregation, merging shards, and the JSON / Markdown / CSV / SVG renderings.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "mavnav/core/error.hpp"
#include "mavnav/core/text.hpp"
#include "mavnav/suite/suite.hpp"

namespace mavnav::suite {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

double median_sorted(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Nearest rank: the smallest value with at least 90 % of the values at or below it.
double p90_sorted(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  const auto rank = static_cast<std::size_t>(std::ceil(0.9 * static_cast<double>(v.size())));
  return v[std::max<std::size_t>(rank, 1) - 1];
}

json number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

double number_from(const json& j, const char* key, double if_null) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return if_null;
  return it->get<double>();
}

json point(const Eigen::Vector3d& p) {
  return json::array({p.x(), p.y(), p.z()});
}

Eigen::Vector3d point_from(const json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

json query_json(const QueryResult& q) {
  return {{"job", q.job},
          {"map", q.map},
          {"map_index", q.map_index},
          {"query", q.query_index},
          {"planner", q.planner},
          {"planner_index", q.planner_index},
          {"source", q.query.source},
          {"start", point(q.query.start)},
          {"goal", point(q.query.goal)},
          {"seed", q.seed},
          {"status", q.status},
          {"reason", q.reason},
          {"verified", q.verified},
          {"violation", q.violation},
          {"length_m", number(q.length_m)},
          {"length_ratio", number(q.length_ratio)},
          {"min_clearance_m", number(q.min_clearance_m)},
          {"waypoints", q.waypoints},
          {"time_ms", number(q.time_ms)},
          {"expansions", q.expansions},
          {"repeatable", q.repeatable}};
}

QueryResult query_from(const json& j) {
  QueryResult q;
  q.job = j.at("job").get<std::int64_t>();
  q.map = j.at("map").get<std::string>();
  q.map_index = j.at("map_index").get<int>();
  q.query_index = j.at("query").get<int>();
  q.planner = j.at("planner").get<std::string>();
  q.planner_index = j.at("planner_index").get<int>();
  q.query.source = j.at("source").get<std::string>();
  q.query.start = point_from(j.at("start"));
  q.query.goal = point_from(j.at("goal"));
  q.seed = j.at("seed").get<std::uint64_t>();
  q.status = j.at("status").get<std::string>();
  q.reason = j.at("reason").get<std::string>();
  q.verified = j.at("verified").get<bool>();
  q.violation = j.at("violation").get<std::string>();
  q.length_m = number_from(j, "length_m", kNaN);
  q.min_clearance_m = number_from(j, "min_clearance_m", kInf);  // null: nothing blocked in reach
  q.waypoints = j.at("waypoints").get<int>();
  q.time_ms = number_from(j, "time_ms", kNaN);
  q.expansions = j.at("expansions").get<std::int64_t>();
  q.repeatable = j.at("repeatable").get<bool>();
  return q;
}

// Every field but the measured time.
bool same_answer(const QueryResult& a, const QueryResult& b) {
  return a.job == b.job && a.map == b.map && a.planner == b.planner &&
         a.query.start == b.query.start && a.query.goal == b.query.goal && a.status == b.status &&
         a.verified == b.verified && a.length_m == b.length_m &&
         a.min_clearance_m == b.min_clearance_m && a.waypoints == b.waypoints &&
         a.expansions == b.expansions && a.seed == b.seed;
}

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : "–";
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

// Milliseconds with about three significant digits.
std::string ms(double v) {
  if (!std::isfinite(v)) return "–";
  if (v < 1.0) return fixed(v, 3);
  if (v < 10.0) return fixed(v, 2);
  if (v < 100.0) return fixed(v, 1);
  return fixed(v, 0);
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace

void aggregate(SuiteResult& result) {
  // The best verified length of each (map, query) over every planner that ran it.
  std::map<std::pair<int, int>, double> best;
  for (const QueryResult& q : result.queries) {
    if (!q.verified) continue;
    const auto key = std::make_pair(q.map_index, q.query_index);
    const auto it = best.find(key);
    if (it == best.end() || q.length_m < it->second) best[key] = q.length_m;
  }
  for (QueryResult& q : result.queries) {
    q.length_ratio = kNaN;
    if (!q.verified) continue;
    const double b = best.at({q.map_index, q.query_index});
    q.length_ratio = b > 0.0 ? q.length_m / b : 1.0;
  }
  result.rows.clear();
  for (std::size_t mi = 0; mi < result.maps.size(); ++mi) {
    for (std::size_t pi = 0; pi < result.planners.size(); ++pi) {
      SummaryRow row;
      row.map = result.maps[mi];
      row.planner = result.planners[pi];
      std::vector<double> times;
      std::vector<double> ratios;
      for (const QueryResult& q : result.queries) {
        if (q.map_index != static_cast<int>(mi) || q.planner_index != static_cast<int>(pi)) {
          continue;
        }
        ++row.queries;
        times.push_back(q.time_ms);
        if (q.status == "ok" && !q.verified) ++row.violations;
        if (!q.verified) continue;
        ++row.succeeded;
        ratios.push_back(q.length_ratio);
        row.min_clearance_m = std::isnan(row.min_clearance_m)
                                  ? q.min_clearance_m
                                  : std::min(row.min_clearance_m, q.min_clearance_m);
      }
      if (row.queries == 0) continue;
      std::sort(times.begin(), times.end());
      std::sort(ratios.begin(), ratios.end());
      row.success_rate = static_cast<double>(row.succeeded) / row.queries;
      row.median_ms = median_sorted(times);
      row.p90_ms = p90_sorted(times);
      row.median_length_ratio = median_sorted(ratios);
      result.rows.push_back(row);
    }
  }
}

SuiteResult merge_results(const std::vector<SuiteResult>& parts) {
  if (parts.empty()) throw Error(ErrorKind::kBadInput, "merge: no results given");
  SuiteResult merged;
  const SuiteResult& first = parts.front();
  merged.suite = first.suite;
  merged.total_jobs = first.total_jobs;
  merged.maps = first.maps;
  merged.planners = first.planners;
  merged.shard = "merged";
  std::map<std::int64_t, QueryResult> by_job;
  std::set<std::string> seen_notes;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const SuiteResult& part = parts[i];
    const std::string which =
        "merge: part " + std::to_string(i + 1) + " (shard " + part.shard + ")";
    if (part.suite != merged.suite || part.total_jobs != merged.total_jobs ||
        part.maps != merged.maps || part.planners != merged.planners) {
      throw Error(ErrorKind::kBadInput, which + " is from another suite or run (suite '" +
                                            part.suite + "', " + std::to_string(part.total_jobs) +
                                            " jobs; expected '" + merged.suite + "', " +
                                            std::to_string(merged.total_jobs) +
                                            " jobs, same maps, planners and filters)");
    }
    for (const std::string& note : part.notes) {
      if (seen_notes.insert(note).second) merged.notes.push_back(note);
    }
    for (const QueryResult& q : part.queries) {
      const auto [it, inserted] = by_job.emplace(q.job, q);
      if (!inserted && !same_answer(it->second, q)) {
        throw Error(ErrorKind::kBadInput,
                    which + ": job " + std::to_string(q.job) + " disagrees with an earlier part");
      }
    }
  }
  for (auto& [job, q] : by_job) merged.queries.push_back(std::move(q));
  aggregate(merged);
  return merged;
}

std::string to_json(const SuiteResult& result) {
  json rows = json::array();
  for (const SummaryRow& r : result.rows) {
    rows.push_back({{"map", r.map},
                    {"planner", r.planner},
                    {"queries", r.queries},
                    {"succeeded", r.succeeded},
                    {"success_rate", r.success_rate},
                    {"median_ms", number(r.median_ms)},
                    {"p90_ms", number(r.p90_ms)},
                    {"median_length_ratio", number(r.median_length_ratio)},
                    {"min_clearance_m", number(r.min_clearance_m)},
                    {"violations", r.violations}});
  }
  json queries = json::array();
  for (const QueryResult& q : result.queries) queries.push_back(query_json(q));
  const json out = {
      {"suite", result.suite}, {"shard", result.shard},       {"total_jobs", result.total_jobs},
      {"maps", result.maps},   {"planners", result.planners}, {"notes", result.notes},
      {"rows", rows},          {"queries", queries}};
  return out.dump(1) + "\n";
}

SuiteResult results_from_json(const std::string& text, const std::string& what) {
  SuiteResult result;
  try {
    const json j = json::parse(text);
    result.suite = j.at("suite").get<std::string>();
    result.shard = j.at("shard").get<std::string>();
    result.total_jobs = j.at("total_jobs").get<std::int64_t>();
    result.maps = j.at("maps").get<std::vector<std::string>>();
    result.planners = j.at("planners").get<std::vector<std::string>>();
    result.notes = j.at("notes").get<std::vector<std::string>>();
    for (const json& q : j.at("queries")) result.queries.push_back(query_from(q));
  } catch (const json::exception& e) {
    throw Error(ErrorKind::kBadInput,
                what + ": not a `mavnav bench suite --json` result (" + e.what() + ")");
  }
  for (const QueryResult& q : result.queries) {
    if (q.map_index < 0 || q.map_index >= static_cast<int>(result.maps.size()) ||
        q.planner_index < 0 || q.planner_index >= static_cast<int>(result.planners.size())) {
      throw Error(ErrorKind::kBadInput,
                  what + ": job " + std::to_string(q.job) + " names a map or planner not listed");
    }
  }
  aggregate(result);
  return result;
}

std::string to_markdown(const SuiteResult& result) {
  std::ostringstream s;
  s << "| map | planner | queries | success | median ms | p90 ms | median length ratio | "
       "min clearance m | rejected |\n"
    << "|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const SummaryRow& r : result.rows) {
    s << "| " << r.map << " | " << r.planner << " | " << r.queries << " | "
      << fixed(100.0 * r.success_rate, 0) << " % | " << ms(r.median_ms) << " | " << ms(r.p90_ms)
      << " | " << fixed(r.median_length_ratio, 3) << " | " << fixed(r.min_clearance_m, 2) << " | "
      << r.violations << " |\n";
  }
  if (!result.notes.empty()) s << "\nNotes:\n";
  for (const std::string& note : result.notes) s << "- " << note << '\n';
  return s.str();
}

std::string to_csv(const SuiteResult& result) {
  std::ostringstream s;
  s << std::setprecision(10)
    << "job,map,query,planner,source,sx,sy,sz,gx,gy,gz,status,verified,length_m,length_ratio,"
       "min_clearance_m,waypoints,time_ms,expansions,repeatable,reason\n";
  for (const QueryResult& q : result.queries) {
    s << q.job << ',' << csv_field(q.map) << ',' << q.query_index << ',' << csv_field(q.planner)
      << ',' << csv_field(q.query.source) << ',' << q.query.start.x() << ',' << q.query.start.y()
      << ',' << q.query.start.z() << ',' << q.query.goal.x() << ',' << q.query.goal.y() << ','
      << q.query.goal.z() << ',' << q.status << ',' << (q.verified ? 1 : 0) << ',' << q.length_m
      << ',';
    if (std::isfinite(q.length_ratio)) s << q.length_ratio;
    s << ',';
    if (std::isfinite(q.min_clearance_m)) s << q.min_clearance_m;
    s << ',' << q.waypoints << ',' << q.time_ms << ',' << q.expansions << ','
      << (q.repeatable ? 1 : 0) << ',' << csv_field(q.violation.empty() ? q.reason : q.violation)
      << '\n';
  }
  return s.str();
}

std::string to_svg(const SuiteResult& result) {
  constexpr double kWidth = 720.0;
  constexpr double kHeight = 440.0;
  constexpr double kLeft = 70.0;
  constexpr double kRight = 180.0;
  constexpr double kTop = 40.0;
  constexpr double kBottom = 50.0;
  static const char* const kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                         "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  struct Dot {
    double log_ms;
    double ratio;
    int planner;
  };
  std::vector<Dot> dots;
  for (const QueryResult& q : result.queries) {
    if (!q.verified || !std::isfinite(q.length_ratio) || !std::isfinite(q.time_ms)) continue;
    dots.push_back({std::log10(std::max(q.time_ms, 1e-3)), q.length_ratio, q.planner_index});
  }
  double x0 = -1.0;
  double x1 = 1.0;
  double y1 = 1.1;
  if (!dots.empty()) {
    x0 = std::floor(dots.front().log_ms);
    x1 = std::ceil(dots.front().log_ms);
    for (const Dot& d : dots) {
      x0 = std::min(x0, std::floor(d.log_ms));
      x1 = std::max(x1, std::ceil(d.log_ms));
      y1 = std::max(y1, d.ratio);
    }
    if (x1 <= x0) x1 = x0 + 1.0;
  }
  y1 = std::ceil(y1 * 10.0) / 10.0;
  const double y0 = 1.0;
  const double plot_w = kWidth - kLeft - kRight;
  const double plot_h = kHeight - kTop - kBottom;
  const auto px = [&](double x) { return kLeft + (x - x0) / (x1 - x0) * plot_w; };
  const auto py = [&](double y) { return kTop + (1.0 - (y - y0) / (y1 - y0)) * plot_h; };
  std::ostringstream s;
  s << std::fixed << std::setprecision(1);
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kWidth << "\" height=\"" << kHeight
    << "\" viewBox=\"0 0 " << kWidth << ' ' << kHeight << "\" font-family=\"sans-serif\" "
    << "font-size=\"12\">\n"
    << "<rect x=\"0\" y=\"0\" width=\"" << kWidth << "\" height=\"" << kHeight
    << "\" fill=\"white\"/>\n"
    << "<text x=\"" << kLeft << "\" y=\"24\" font-size=\"15\">" << xml_escape(result.suite)
    << ": planning time vs length ratio (" << dots.size() << " verified paths)</text>\n"
    << "<rect x=\"" << kLeft << "\" y=\"" << kTop << "\" width=\"" << plot_w << "\" height=\""
    << plot_h << "\" fill=\"none\" stroke=\"black\"/>\n";
  // Integer counters: a float counter accumulates rounding and may skip or repeat the last line.
  const int x_lines = static_cast<int>(std::floor(x1 - x0 + 1e-9));
  for (int i = 0; i <= x_lines; ++i) {
    const double x = x0 + i;
    s << "<line x1=\"" << px(x) << "\" y1=\"" << kTop << "\" x2=\"" << px(x) << "\" y2=\""
      << kTop + plot_h << "\" stroke=\"#ddd\"/>\n"
      << "<text x=\"" << px(x) << "\" y=\"" << kTop + plot_h + 16 << "\" text-anchor=\"middle\">"
      << std::setprecision(3) << std::pow(10.0, x) << std::setprecision(1) << "</text>\n";
  }
  const double y_step = (y1 - y0) > 1.0 ? 0.5 : 0.1;
  const int y_lines = static_cast<int>(std::floor((y1 - y0) / y_step + 1e-9));
  for (int i = 0; i <= y_lines; ++i) {
    const double y = y0 + i * y_step;
    s << "<line x1=\"" << kLeft << "\" y1=\"" << py(y) << "\" x2=\"" << kLeft + plot_w << "\" y2=\""
      << py(y) << "\" stroke=\"#ddd\"/>\n"
      << "<text x=\"" << kLeft - 6 << "\" y=\"" << py(y) + 4 << "\" text-anchor=\"end\">"
      << std::setprecision(2) << y << std::setprecision(1) << "</text>\n";
  }
  s << "<text x=\"" << kLeft + plot_w / 2 << "\" y=\"" << kHeight - 10
    << "\" text-anchor=\"middle\">time per query (ms, log scale)</text>\n"
    << "<text x=\"16\" y=\"" << kTop + plot_h / 2
    << "\" text-anchor=\"middle\" transform=\"rotate(-90 16 " << kTop + plot_h / 2
    << ")\">length / best length of the query</text>\n";
  for (const Dot& d : dots) {
    s << "<circle cx=\"" << px(d.log_ms) << "\" cy=\"" << py(d.ratio) << "\" r=\"3\" fill=\""
      << kColours[d.planner % 10] << "\" fill-opacity=\"0.6\"/>\n";
  }
  for (std::size_t i = 0; i < result.planners.size(); ++i) {
    const double y = kTop + 10.0 + 20.0 * static_cast<double>(i);
    s << "<rect x=\"" << kLeft + plot_w + 16 << "\" y=\"" << y - 8 << "\" width=\"10\" "
      << "height=\"10\" fill=\"" << kColours[i % 10] << "\"/>\n"
      << "<text x=\"" << kLeft + plot_w + 32 << "\" y=\"" << y + 1 << "\">"
      << xml_escape(result.planners[i]) << "</text>\n";
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace mavnav::suite
