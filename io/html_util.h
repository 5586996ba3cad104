// The pieces the HTML pages share (io/report_html.h, io/verify_html.h): text escaped for HTML,
// numbers formatted (a dash for NaN), and the pages' style sheet.
#ifndef LPCAL_IO_HTML_UTIL_H_
#define LPCAL_IO_HTML_UTIL_H_

#include <string>

namespace lpcal {

std::string HtmlEscape(const std::string& s);
// printf-formatted, or "&ndash;" when not finite.
std::string HtmlNumber(double v, const char* format = "%.6g");
// The <style> element of lpcal's pages.
const char* HtmlStyle();

}  // namespace lpcal

#endif  // LPCAL_IO_HTML_UTIL_H_
