// The flight plot: a flight log as one SVG of stacked time series (position error, speed, rotor
// speeds, rotor energy) that tells the flight's story at a glance without any external tool.
// Series are <polyline> elements with ids `series-<name>`, so a script or a test can find them.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

#include "mavnav/view/records.hpp"

namespace mavnav::view {

struct PlotOptions {
  std::string title = "mavnav flight";
  double width_px = 960.0;
  double panel_height_px = 170.0;
  std::size_t max_points_per_series = 4000;  // longer logs are thinned by a constant stride
  RotorPowerModel power;
};

struct PlotStats {
  std::vector<std::string> series;  // ids written, in order
  std::size_t points_per_series = 0;
};

// Writes the SVG document to `out`. Throws mavnav::Error(kBadInput) on a log with fewer than two
// rows, kIo when `out` fails.
PlotStats write_flight_plot_svg(std::ostream& out, const FlightLog& log,
                                const PlotOptions& options = {});

}  // namespace mavnav::view
