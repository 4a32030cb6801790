// Small text helpers shared by the writers of HTML and SVG (the viewer, the flight plot and the
// benchmark report), so that every page escapes the same way.
#pragma once

#include <ios>
#include <sstream>
#include <string>
#include <string_view>

namespace mavnav {

// Escapes the characters XML and HTML give meaning to in text and in double-quoted attributes.
inline std::string xml_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// `v` with `decimals` digits after the point, then `unit` (e.g. "2.50 m"), for labels and tables.
inline std::string format_number(double v, int decimals, const char* unit) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(decimals);
  s << v << unit;
  return s.str();
}

}  // namespace mavnav
