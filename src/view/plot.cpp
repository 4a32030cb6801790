#include "mavnav/view/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <sstream>

#include "mavnav/core/error.hpp"
#include "mavnav/core/text.hpp"

namespace mavnav::view {
namespace {

struct Series {
  std::string id;
  std::string label;
  std::string color;
  std::vector<double> values;  // one per kept row
};

struct Panel {
  std::string title;
  std::string unit;
  std::vector<Series> series;
};

std::string fixed(double v, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

// A round tick step giving about `target` intervals over `range`.
double tick_step(double range, int target) {
  const double raw = range / target;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double k : {1.0, 2.0, 5.0})
    if (k * power >= raw) return k * power;
  return 10.0 * power;
}

int decimals_for(double step) {
  return step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
}

}  // namespace

PlotStats write_flight_plot_svg(std::ostream& out, const FlightLog& log,
                                const PlotOptions& options) {
  if (log.rows.size() < 2)
    throw Error(ErrorKind::kBadInput, "plot: the flight log needs at least two rows");
  const std::size_t count = log.rows.size();
  const std::size_t limit = std::max<std::size_t>(2, options.max_points_per_series);
  const std::size_t stride = std::max<std::size_t>(1, (count + limit - 1) / limit);
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < count; i += stride) keep.push_back(i);
  if (keep.back() != count - 1) keep.push_back(count - 1);

  const std::vector<double> energy = cumulative_rotor_energy(log, options.power);
  const auto column = [&](auto&& value) {
    std::vector<double> v;
    v.reserve(keep.size());
    for (const std::size_t i : keep) v.push_back(value(i));
    return v;
  };
  std::vector<Panel> panels;
  {
    Panel p{"Position error", "m", {}};
    if (log.has_setpoint) {
      p.series.push_back(
          {"position_error", "|position − set-point|", "#d62728", column([&](std::size_t i) {
             return (log.rows[i].position - log.rows[i].setpoint).norm();
           })});
    }
    if (log.has_estimate) {
      p.series.push_back(
          {"estimate_error", "|estimate − position|", "#9467bd", column([&](std::size_t i) {
             return (log.rows[i].estimate - log.rows[i].position).norm();
           })});
    }
    if (!p.series.empty()) panels.push_back(std::move(p));
  }
  panels.push_back(
      {"Speed", "m/s", {{"speed", "|velocity|", "#1f77b4", column([&](std::size_t i) {
                           if (log.has_velocity) return log.rows[i].velocity.norm();
                           const std::size_t j = i == 0 ? 1 : i;
                           const double dt = log.rows[j].t - log.rows[j - 1].t;
                           return dt > 0
                                      ? (log.rows[j].position - log.rows[j - 1].position).norm() /
                                            dt
                                      : 0.0;
                         })}}});
  if (log.has_rotor_speeds) {
    static const char* kColors[6] = {"#e41a1c", "#377eb8", "#4daf4a",
                                     "#984ea3", "#ff7f00", "#a65628"};
    Panel p{"Rotor speeds", "rad/s", {}};
    for (int r = 0; r < 6; ++r) {
      // Built by appending: GCC 12 warns falsely (-Wrestrict) on "literal" + std::to_string.
      std::string id = "w", label = "ω";
      id += static_cast<char>('1' + r);
      label += static_cast<char>('1' + r);
      p.series.push_back({id, label, kColors[r], column([&](std::size_t i) {
                            return log.rows[i].rotor_speeds_rad_s[r];
                          })});
    }
    panels.push_back(std::move(p));
    panels.push_back({"Rotor energy (Σ k_f·k_m·|ω|³·Δt)",
                      "J",
                      {{"energy", "cumulative energy", "#2ca02c",
                        column([&](std::size_t i) { return energy[i]; })}}});
  }

  const double width = options.width_px, panel_h = options.panel_height_px;
  const double left = 70, right = 150, top = 40, gap = 34;
  const double plot_w = width - left - right;
  const double height = top + panels.size() * (panel_h + gap) + 20;
  const double t0 = log.rows.front().t, t1 = log.rows.back().t;
  const double t_span = std::max(t1 - t0, 1e-9);
  const double t_step = tick_step(t_span, 8);

  std::ostringstream svg;
  svg << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << fixed(width, 0) << "\" height=\""
      << fixed(height, 0) << "\" viewBox=\"0 0 " << fixed(width, 0) << ' ' << fixed(height, 0)
      << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n"
      << "<text x=\"" << left << "\" y=\"22\" font-size=\"15\" font-weight=\"bold\">"
      << xml_escape(options.title) << "</text>\n";
  PlotStats stats;
  stats.points_per_series = keep.size();
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const Panel& panel = panels[p];
    const double y0 = top + p * (panel_h + gap);
    double lo = 0.0, hi = 0.0;
    for (const Series& s : panel.series) {
      for (const double v : s.values) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
    if (hi - lo < 1e-12) hi = lo + 1.0;
    const double v_step = tick_step(hi - lo, 4);
    lo = std::floor(lo / v_step) * v_step;
    hi = std::ceil(hi / v_step) * v_step;
    const auto px = [&](double t) { return left + (t - t0) / t_span * plot_w; };
    const auto py = [&](double v) { return y0 + panel_h - (v - lo) / (hi - lo) * panel_h; };
    svg << "<g id=\"panel-" << p << "\">\n"
        << "<text x=\"" << left << "\" y=\"" << fixed(y0 - 6, 1) << "\" font-weight=\"bold\">"
        << xml_escape(panel.title) << " (" << xml_escape(panel.unit) << ")</text>\n"
        << "<rect x=\"" << left << "\" y=\"" << fixed(y0, 1) << "\" width=\"" << fixed(plot_w, 1)
        << "\" height=\"" << fixed(panel_h, 1) << "\" fill=\"none\" stroke=\"#888\"/>\n";
    const int v_decimals = decimals_for(v_step);
    for (int k = 0; k <= 1000; ++k) {
      const double v = lo + k * v_step;
      if (v > hi + v_step * 1e-6) break;
      svg << "<line x1=\"" << left << "\" x2=\"" << fixed(left + plot_w, 1) << "\" y1=\""
          << fixed(py(v), 1) << "\" y2=\"" << fixed(py(v), 1) << "\" stroke=\"#eee\"/>"
          << "<text x=\"" << left - 6 << "\" y=\"" << fixed(py(v) + 4, 1)
          << "\" text-anchor=\"end\">" << fixed(v, v_decimals) << "</text>\n";
    }
    const int t_decimals = decimals_for(t_step);
    for (int k = 0; k <= 1000; ++k) {
      const double t = std::ceil(t0 / t_step) * t_step + k * t_step;
      if (t > t1 + t_step * 1e-6) break;
      svg << "<line x1=\"" << fixed(px(t), 1) << "\" x2=\"" << fixed(px(t), 1) << "\" y1=\""
          << fixed(y0 + panel_h, 1) << "\" y2=\"" << fixed(y0 + panel_h + 4, 1)
          << "\" stroke=\"#888\"/><text x=\"" << fixed(px(t), 1) << "\" y=\""
          << fixed(y0 + panel_h + 15, 1) << "\" text-anchor=\"middle\">" << fixed(t, t_decimals)
          << (k == 0 ? " s" : "") << "</text>\n";
    }
    // Waypoint switches mark the legs of the mission.
    for (std::size_t i = 1; i < count; ++i) {
      if (log.rows[i].waypoint != log.rows[i - 1].waypoint && log.rows[i].waypoint >= 0) {
        svg << "<line class=\"waypoint\" x1=\"" << fixed(px(log.rows[i].t), 1) << "\" x2=\""
            << fixed(px(log.rows[i].t), 1) << "\" y1=\"" << fixed(y0, 1) << "\" y2=\""
            << fixed(y0 + panel_h, 1) << "\" stroke=\"#bbb\" stroke-dasharray=\"3,3\"/>\n";
      }
    }
    for (std::size_t s = 0; s < panel.series.size(); ++s) {
      const Series& series = panel.series[s];
      stats.series.push_back(series.id);
      svg << "<polyline id=\"series-" << series.id << "\" fill=\"none\" stroke=\"" << series.color
          << "\" stroke-width=\"1.2\" points=\"";
      for (std::size_t k = 0; k < keep.size(); ++k) {
        svg << (k ? " " : "") << fixed(px(log.rows[keep[k]].t), 2) << ','
            << fixed(py(series.values[k]), 2);
      }
      svg << "\"/>\n";
      const double ly = y0 + 12 + s * 15;
      svg << "<line x1=\"" << fixed(left + plot_w + 10, 1) << "\" x2=\""
          << fixed(left + plot_w + 28, 1) << "\" y1=\"" << fixed(ly - 4, 1) << "\" y2=\""
          << fixed(ly - 4, 1) << "\" stroke=\"" << series.color << "\" stroke-width=\"2\"/>"
          << "<text x=\"" << fixed(left + plot_w + 32, 1) << "\" y=\"" << fixed(ly, 1) << "\">"
          << xml_escape(series.label) << "</text>\n";
    }
    svg << "</g>\n";
  }
  svg << "</svg>\n";
  const std::string text = svg.str();
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!out) throw Error(ErrorKind::kIo, "plot: writing the SVG failed");
  return stats;
}

}  // namespace mavnav::view
