#include "io/html_util.h"

#include <cmath>
#include <cstdio>

namespace lpcal {

std::string HtmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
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

std::string HtmlNumber(double v, const char* format) {
  if (!std::isfinite(v)) return "&ndash;";
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

const char* HtmlStyle() {
  return "<style>"
         "body{font-family:sans-serif;margin:2em;max-width:1100px;color:#222}"
         "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #ccc;padding:2px "
         "8px;text-align:right}th{background:#f0f0f0}td:first-child{text-align:left}"
         "tr.fixed{color:#888}.ok{color:#1a7f37;font-weight:bold}.bad{color:#b42318;"
         "font-weight:bold}.swatch{display:inline-block;width:12px;height:12px;margin:0 4px 0 "
         "10px;vertical-align:middle}section{margin-bottom:2em}ul.warnings li{color:#b42318}"
         "</style>";
}

}  // namespace lpcal
