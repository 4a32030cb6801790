#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "mavnav/core/error.hpp"
#include "mavnav/view/plot.hpp"

namespace mavnav::view {
namespace {

FlightLog synthetic_log(int rows) {
  FlightLog log;
  log.has_setpoint = log.has_estimate = log.has_rotor_speeds = log.has_velocity = true;
  for (int i = 0; i < rows; ++i) {
    FlightLogRow r;
    r.t = i * 0.01;
    r.position = Eigen::Vector3d(r.t, 0, 1);
    r.setpoint = r.position + Eigen::Vector3d(0, 0.05, 0);
    r.estimate = r.position;
    r.velocity = Eigen::Vector3d(1, 0, 0);
    r.rotor_speeds_rad_s.fill(540.0 + i % 7);
    r.waypoint = i < rows / 2 ? 0 : 1;
    log.rows.push_back(r);
  }
  return log;
}

// A strict little XML well-formedness check: every tag closes in order, attributes are quoted,
// and text holds no raw '<' or stray '&'. Hand-written (std::regex recurses per character and
// overflows the stack on a long points attribute under ASan).
bool name_char(char c, bool first) {
  return std::isalpha(static_cast<unsigned char>(c)) || c == '_' || c == ':' ||
         (!first && (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '.'));
}

bool tag_well_formed(const std::string& tag, std::string& name) {
  std::size_t i = 0;
  while (i < tag.size() && name_char(tag[i], i == 0)) ++i;
  if (i == 0) return false;
  name = tag.substr(0, i);
  while (true) {
    const std::size_t before = i;
    while (i < tag.size() && std::isspace(static_cast<unsigned char>(tag[i]))) ++i;
    if (i == tag.size()) return true;
    if (i == before) return false;  // attributes are separated by white space
    const std::size_t start = i;
    while (i < tag.size() && name_char(tag[i], i == start)) ++i;
    if (i == start || i + 1 >= tag.size() || tag[i] != '=' || tag[i + 1] != '"') return false;
    const std::size_t close = tag.find('"', i + 2);
    if (close == std::string::npos) return false;
    if (tag.substr(i + 2, close - i - 2).find('<') != std::string::npos) return false;
    i = close + 1;
  }
}

bool well_formed(const std::string& xml, std::string& why) {
  std::vector<std::string> open;
  std::size_t i = 0;
  while (i < xml.size()) {
    if (xml[i] == '<') {
      const std::size_t end = xml.find('>', i);
      if (end == std::string::npos) return why = "unterminated tag", false;
      std::string tag = xml.substr(i + 1, end - i - 1);
      i = end + 1;
      if (tag.starts_with("?")) continue;
      if (tag.starts_with("/")) {
        if (open.empty() || open.back() != tag.substr(1)) return why = "mismatched </" + tag, false;
        open.pop_back();
        continue;
      }
      const bool self_closing = tag.ends_with("/");
      if (self_closing) tag.pop_back();
      std::string name;
      if (!tag_well_formed(tag, name)) return why = "malformed tag <" + tag.substr(0, 80), false;
      if (!self_closing) open.push_back(name);
    } else {
      if (xml[i] == '&') {
        bool known = false;
        for (const char* e : {"&lt;", "&gt;", "&amp;", "&quot;", "&apos;"})
          known = known || xml.compare(i, std::strlen(e), e) == 0;
        if (!known) return why = "stray &", false;
      }
      ++i;
    }
  }
  if (!open.empty()) return why = "unclosed <" + open.back() + ">", false;
  return true;
}

std::size_t point_count(const std::string& svg, const std::string& id) {
  const std::size_t at = svg.find("id=\"series-" + id + "\"");
  if (at == std::string::npos) return 0;
  const std::size_t begin = svg.find("points=\"", at) + 8;
  const std::string points = svg.substr(begin, svg.find('"', begin) - begin);
  return static_cast<std::size_t>(std::count(points.begin(), points.end(), ','));
}

TEST(Plot, WellFormednessCheckRejectsBrokenXml) {
  std::string why;
  EXPECT_TRUE(well_formed("<?xml v?><a x=\"1\"><b/>t &amp; u</a>", why)) << why;
  EXPECT_FALSE(well_formed("<a><b></a>", why));
  EXPECT_FALSE(well_formed("<a x=1></a>", why));
  EXPECT_FALSE(well_formed("<a>x & y</a>", why));
  EXPECT_FALSE(well_formed("<a>", why));
}

TEST(Plot, WritesWellFormedSvgWithEverySeries) {
  const FlightLog log = synthetic_log(500);
  std::ostringstream out;
  PlotOptions options;
  options.title = "flight <1> & co";
  const PlotStats stats = write_flight_plot_svg(out, log, options);
  const std::string svg = out.str();
  std::string why;
  EXPECT_TRUE(well_formed(svg, why)) << why;
  const std::vector<std::string> expected = {
      "position_error", "estimate_error", "speed", "w1", "w2", "w3", "w4", "w5", "w6", "energy"};
  EXPECT_EQ(stats.series, expected);
  for (const auto& id : expected) EXPECT_EQ(point_count(svg, id), 500u) << id;
  EXPECT_NE(svg.find("flight &lt;1&gt; &amp; co"), std::string::npos);
  EXPECT_EQ(std::count(svg.begin(), svg.end(), '\n') > 10, true);
  // One waypoint switch, drawn once per panel (4 panels).
  std::size_t switches = 0;
  for (std::size_t at = 0; (at = svg.find("class=\"waypoint\"", at)) != std::string::npos; ++at)
    ++switches;
  EXPECT_EQ(switches, 4u);
}

TEST(Plot, ParsesAsXmlWithPython) {
  if (std::system("python3 -c 'import xml.etree.ElementTree' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "python3 absent: the in-test well-formedness check still ran";
  const auto path = std::filesystem::temp_directory_path() / "mavnav_plot_test.svg";
  {
    std::ofstream out(path);
    (void)write_flight_plot_svg(out, synthetic_log(50));
  }
  const std::string command =
      "python3 -c \"import sys,xml.etree.ElementTree as E; r=E.parse(sys.argv[1]).getroot(); "
      "ids=[p.get('id') for p in r.iter('{http://www.w3.org/2000/svg}polyline')]; "
      "sys.exit(0 if ids==['series-position_error','series-estimate_error','series-speed',"
      "'series-w1','series-w2','series-w3','series-w4','series-w5','series-w6','series-energy']"
      " else 1)\" " +
      path.string();
  EXPECT_EQ(std::system(command.c_str()), 0);
  std::filesystem::remove(path);
}

TEST(Plot, ThinsLongLogsAndOmitsAbsentSeries) {
  FlightLog log = synthetic_log(10000);
  log.has_estimate = false;
  log.has_rotor_speeds = false;
  std::ostringstream out;
  const PlotStats stats = write_flight_plot_svg(out, log);
  // Stride ⌈10000/4000⌉ = 3 keeps rows 0, 3, …, 9999: 3334 points.
  EXPECT_EQ(stats.points_per_series, 3334u);
  EXPECT_EQ(stats.series, (std::vector<std::string>{"position_error", "speed"}));
  EXPECT_EQ(point_count(out.str(), "speed"), 3334u);
}

TEST(Plot, RejectsTooShortLog) {
  std::ostringstream out;
  EXPECT_THROW(write_flight_plot_svg(out, synthetic_log(1)), Error);
}

}  // namespace
}  // namespace mavnav::view
