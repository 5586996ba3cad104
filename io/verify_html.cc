#include "io/verify_html.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "io/atomic_file.h"
#include "io/html_util.h"

namespace lpcal {

namespace {

void TestRow(std::ostringstream& h, const std::string& name, double statistic, double threshold,
             double p, double alpha, bool passed, const std::string& unit) {
  h << "<tr><td>" << HtmlEscape(name) << "</td><td>" << HtmlNumber(statistic, "%.4g") << unit
    << "</td><td>" << HtmlNumber(threshold, "%.4g") << unit << "</td><td>" << HtmlNumber(p, "%.3g")
    << "</td><td>" << HtmlNumber(alpha, "%.3g") << "</td><td class=\""
    << (passed ? "ok\">pass" : "bad\">fail") << "</td></tr>";
}

}  // namespace

std::string VerifyHtml(const VerifyRecord& v) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>lpcal verify"
       "</title>"
    << HtmlStyle() << "</head><body>\n<h1>lpcal verify</h1><p>Calibration "
    << HtmlEscape(v.calibration_path) << " (SHA-256 "
    << HtmlEscape(v.calibration_sha256.substr(0, 12)) << "&hellip;), new scans "
    << HtmlEscape(v.scans_path) << ".</p>\n";
  h << "<section id=\"decision\"><h2>Decision</h2><p class=\"" << (v.holds ? "ok" : "bad") << "\">"
    << (v.holds ? "HOLDS: the calibration still fits this cell" : "DOES NOT HOLD: recalibrate")
    << "</p><p>False-alarm rate " << HtmlNumber(v.false_alarm, "%.3g")
    << " (the chance of this page saying &ldquo;does not hold&rdquo; for a calibration that "
       "still holds, when the stated robot accuracy is right). Likely cause: "
    << ToString(v.cause) << ".</p><ul>";
  for (const std::string& r : v.reasons) h << "<li>" << HtmlEscape(r) << "</li>";
  h << "</ul>";
  if (!v.warnings.empty()) {
    h << "<ul class=\"warnings\">";
    for (const std::string& w : v.warnings) h << "<li>" << HtmlEscape(w) << "</li>";
    h << "</ul>";
  }
  h << "<p>DEV " << HtmlNumber(v.dev_mm, "%.5f") << " mm on these scans, the calibration's "
    << HtmlNumber(v.calibration_dev_mm, "%.5f") << " mm; detection noise "
    << HtmlNumber(v.sigma_v_px, "%.3g") << " px ("
    << (v.sigma_v_measured ? "measured on these scans" : "the calibration's")
    << ").</p></section>\n";

  h << "<section id=\"tests\"><h2>Tests</h2><table><tr><th>test</th><th>statistic</th>"
       "<th>threshold</th><th>p</th><th>false-alarm share</th><th></th></tr>";
  TestRow(h, "residuals: sum of squares", v.statistic_mm2, v.threshold_mm2, v.p_value,
          v.alpha_consistency, v.consistent, " mm&sup2;");
  if (v.parameters.dof > 0) {
    TestRow(h, "parameters: d² (" + std::to_string(v.parameters.dof) + " dof)", v.parameters.d2,
            v.parameters.threshold, v.parameters.p_value, v.alpha_consistency, v.parameters.passed,
            "");
  }
  if (v.hand_eye.dof > 0) {
    TestRow(h, "  of which the hand-eye (" + std::to_string(v.hand_eye.dof) + " dof)",
            v.hand_eye.d2, v.hand_eye.threshold, v.hand_eye.p_value, v.alpha_consistency,
            v.hand_eye.passed, "");
  }
  if (v.intrinsics.dof > 0) {
    TestRow(h, "  of which the intrinsics (" + std::to_string(v.intrinsics.dof) + " dof)",
            v.intrinsics.d2, v.intrinsics.threshold, v.intrinsics.p_value, v.alpha_consistency,
            v.intrinsics.passed, "");
  }
  if (v.plate_tested) {
    TestRow(h, "plate unmoved: d²", v.plate_d2, v.plate_threshold, v.plate_p_value,
            v.alpha_consistency, v.plate_in_place, "");
  }
  h << "</table><p>(The hand-eye's and the intrinsics' rows say which part moved; the "
       "decision takes the residuals, all parameters and the plate.)</p></section>\n";

  // Per scan: RMS against the expectation, as bars on one scale.
  double top = 0.0;
  for (const VerifyRecord::Scan& s : v.scans) {
    const double n = static_cast<double>(std::max<size_t>(1, s.points));
    top = std::max({top, std::sqrt(s.statistic_mm2 / n), std::sqrt(s.threshold_mm2 / n)});
  }
  h << "<section id=\"scans\"><h2>Per scan</h2><p>Each scan's RMS residual (bar) against its "
       "expectation (|) and its bound (the scan disagrees beyond it).</p><table><tr><th>scan"
       "</th><th>points</th><th>RMS (&micro;m)</th><th>expected</th><th>bound</th><th>mean "
       "(&micro;m)</th><th></th></tr>";
  for (const VerifyRecord::Scan& s : v.scans) {
    const double n = static_cast<double>(std::max<size_t>(1, s.points));
    const double rms = std::sqrt(s.statistic_mm2 / n), expected = std::sqrt(s.expected_mm2 / n),
                 bound = std::sqrt(s.threshold_mm2 / n);
    const double w = 240.0;
    const auto x = [&](double a) { return top > 0 ? w * a / top : 0.0; };
    h << "<tr><td>" << HtmlEscape(s.id) << "</td><td>" << s.points << "</td><td"
      << (s.disagrees ? " class=\"bad\"" : "") << ">" << HtmlNumber(1000 * rms, "%.1f")
      << "</td><td>" << HtmlNumber(1000 * expected, "%.1f") << "</td><td>"
      << HtmlNumber(1000 * bound, "%.1f") << "</td><td>" << HtmlNumber(1000 * s.mean_mm, "%.1f")
      << "</td><td><svg width=\"250\" height=\"12\"><rect x=\"0\" y=\"2\" height=\"8\" width=\""
      << HtmlNumber(x(rms), "%.1f") << "\" fill=\"" << (s.disagrees ? "#b42318" : "#2166ac")
      << "\"/><line x1=\"" << HtmlNumber(x(expected), "%.1f") << "\" x2=\""
      << HtmlNumber(x(expected), "%.1f") << "\" y1=\"0\" y2=\"12\" stroke=\"#222\"/><line x1=\""
      << HtmlNumber(x(bound), "%.1f") << "\" x2=\"" << HtmlNumber(x(bound), "%.1f")
      << "\" y1=\"0\" y2=\"12\" stroke=\"#b42318\" stroke-dasharray=\"2,2\"/></svg></td></tr>";
  }
  h << "</table></section>\n";

  h << "<section id=\"parameters\"><h2>The calibration's parameters</h2><p>How far the new "
       "scans pull each parameter the calibration estimated (one Gauss&ndash;Newton step, the "
       "plate refitted), and that step's std if the calibration still holds.</p>";
  h << "<table><tr><th>parameter</th><th>unit</th><th>pull</th><th>std</th><th>pull / std</th>"
       "</tr>";
  for (int i = 0; i < kNumParams; ++i) {
    if (std::isnan(v.parameter_shift[i])) continue;
    const double z = v.parameter_shift[i] / v.parameter_shift_std[i];
    h << "<tr><td>" << ParamName(i) << "</td><td>" << ParamTable()[i].unit << "</td><td>"
      << HtmlNumber(v.parameter_shift[i], "%.3g") << "</td><td>"
      << HtmlNumber(v.parameter_shift_std[i], "%.2g") << "</td><td"
      << (std::abs(z) > 3.0 ? " class=\"bad\"" : "") << ">" << HtmlNumber(z, "%.1f")
      << "</td></tr>";
  }
  h << "</table></section>\n";

  h << "<section id=\"plate\"><h2>The plate</h2><p>The located plate against the "
       "calibration's pose"
    << (v.plate_tested ? " (the plate stated unmoved: tested)."
                       : " (not tested: the plate "
                         "may have moved).")
    << "</p><table><tr><th>parameter</th><th>located</th><th>shift</th><th>std</th></tr>";
  for (int k = 0; k < kPoseSize; ++k) {
    h << "<tr><td>" << ParamName(kPlateOffset + k) << "</td><td>"
      << HtmlNumber(v.plate_located[k], "%.4f") << "</td><td>"
      << HtmlNumber(v.plate_shift[k], "%.4g") << "</td><td>"
      << HtmlNumber(v.plate_shift_std[k], "%.2g") << "</td></tr>";
  }
  h << "</table></section>\n</body></html>\n";
  return h.str();
}

void WriteVerifyHtml(const VerifyRecord& record, const std::string& path) {
  const std::string html = VerifyHtml(record);
  WriteFileAtomically(path, [&](std::ostream& out) { out << html; });
}

}  // namespace lpcal
