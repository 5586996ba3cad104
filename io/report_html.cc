#include "io/report_html.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>
#include <vector>

#include "io/atomic_file.h"
#include "io/html_util.h"
#include "io/ply_writer.h"
#include "io/png_encode.h"

namespace lpcal {

namespace {

std::string Escape(const std::string& s) { return HtmlEscape(s); }
std::string Num(double v, const char* format = "%.6g") { return HtmlNumber(v, format); }

// Diverging blue - white - red for t in [-1, 1].
std::array<uint8_t, 3> Diverging(double t) {
  t = std::clamp(t, -1.0, 1.0);
  const double a = std::abs(t);
  const double blue[3] = {33, 102, 172}, red[3] = {178, 24, 43}, white[3] = {247, 247, 247};
  const double* end = t < 0 ? blue : red;
  std::array<uint8_t, 3> c{};
  for (int k = 0; k < 3; ++k) c[k] = static_cast<uint8_t>(white[k] + a * (end[k] - white[k]));
  return c;
}

std::string Rgb(const std::array<uint8_t, 3>& c) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "rgb(%d,%d,%d)", c[0], c[1], c[2]);
  return buf;
}

std::string PngImage(const std::vector<uint8_t>& rgba, int w, int h, const std::string& alt,
                     int display_width) {
  return "<img alt=\"" + Escape(alt) + "\" width=\"" + std::to_string(display_width) +
         "\" src=\"data:image/png;base64," + Base64(EncodePng(rgba, w, h)) + "\">";
}

void Summary(std::ostringstream& h, const ResultRecord& r, const ReportData& d) {
  h << "<section id=\"summary\"><h2>Summary</h2><p class=\"" << (r.converged ? "ok" : "bad")
    << "\">" << (r.converged ? "Converged" : "NOT CONVERGED") << "</p><table>"
    << "<tr><th>DEV (exact plate, eq. 12)</th><td>" << Num(r.dev_mm, "%.5f")
    << " mm</td></tr><tr><th>DEV at the initial values</th><td>" << Num(r.dev_initial_mm, "%.5f")
    << " mm</td></tr>";
  if (r.has_points) {
    h << "<tr><th>points in the data / used / accepted / rejected</th><td>" << r.points_in_data
      << " / " << r.points_used << " / " << r.points_accepted << " / " << r.points_rejected
      << " (gate " << Num(r.gate_mm, "%.3f") << " mm)</td></tr>";
  }
  h << "<tr><th>points shown here (all of the scans, accepted / beyond the gate)</th><td>"
    << d.stats.points << " / " << d.stats.rejected << "</td></tr>";
  if (r.has_solver) {
    h << "<tr><th>solver</th><td>" << ToString(r.method) << ", " << r.iterations
      << " iterations</td></tr>";
  }
  h << "</table>";
  if (!r.warnings.empty()) {
    h << "<h3>Warnings</h3><ul class=\"warnings\">";
    for (const std::string& x : r.warnings) h << "<li>" << Escape(x) << "</li>";
    h << "</ul>";
  } else {
    h << "<p>No warnings.</p>";
  }
  h << "</section>\n";
}

void Parameters(std::ostringstream& h, const ResultRecord& r, const ParamVector* truth) {
  const ResultRecord::Uncertainty* u = r.uncertainty.computed ? &r.uncertainty : nullptr;
  h << "<section id=\"parameters\"><h2>Parameters</h2>";
  if (u && u->robot_model == RobotErrorModel::kArm) {
    const ArmErrors& a = r.configuration.uncertainty.arm_errors;
    h << "<p>std: the " << ToString(u->std_is)
      << " estimate (robot: a 6-axis arm's kinematic errors counted, shared by every scan: "
         "joint zeros "
      << Num(a.joint_offset_deg) << "&deg;, link lengths " << Num(a.link_mm) << " mm, twists "
      << Num(a.twist_deg) << "&deg;, joint noise " << Num(a.joint_noise_deg)
      << "&deg; per pose; and rigid per scan " << Num(u->u_robot_mm) << " mm, "
      << Num(u->u_robot_deg) << "&deg;, jitter " << Num(u->u_jitter_mm)
      << " mm; the std of the true geometry. Independent: every point an independent "
         "measurement).</p>";
  } else if (u) {
    h << "<p>std: the " << ToString(u->std_is)
      << " estimate (robot: the robot's stated accuracy u_robot " << Num(u->u_robot_mm) << " mm, "
      << Num(u->u_robot_deg) << "&deg; per scan, jitter " << Num(u->u_jitter_mm)
      << " mm, counted; independent: every point an independent measurement).</p>";
  }
  h << "<table><tr><th>parameter</th><th>unit</th><th>initial</th><th>final</th><th>std</th>"
       "<th>std robot</th><th>std independent</th><th>optimized</th>";
  if (truth) h << "<th>truth</th><th>final &minus; truth</th><th>|error| / std</th>";
  h << "</tr>";
  for (int i = 0; i < kNumParams; ++i) {
    const char* name = ParamName(i);
    const double value = r.configuration.values[i], std = r.std[i];
    const bool free = r.configuration.optimize[i];
    h << "<tr" << (free ? "" : " class=\"fixed\"") << "><td>" << name << "</td><td>"
      << ParamTable()[i].unit << "</td><td>" << Num(r.initial[i], "%.6f") << "</td><td>"
      << Num(value, "%.6f") << "</td><td>" << Num(std, "%.3g") << "</td><td>"
      << Num(u ? u->std_robot[i] : std::nan(""), "%.3g") << "</td><td>"
      << Num(u ? u->std_independent[i] : std::nan(""), "%.3g") << "</td><td>"
      << (free ? "yes" : "fixed") << "</td>";
    if (truth) {
      const double e = value - (*truth)[i];
      h << "<td>" << Num((*truth)[i], "%.6f") << "</td><td>" << Num(e, "%.3g") << "</td><td>"
        << Num(std > 0 ? std::abs(e) / std : std::nan(""), "%.2f") << "</td>";
    }
    h << "</tr>";
  }
  h << "</table></section>\n";
}

// The tool and user frame in the scans' convention (io/robot_frames.h), as robot_frames holds
// them and the lines to type into the controller.
void RobotFramesSection(std::ostringstream& h, const ResultRecord& r) {
  if (!r.has_robot_frames) return;
  const RobotFrames& f = r.robot_frames;
  const int n = PoseNumbers(f.convention);
  h << "<section id=\"robot-frames\"><h2>Robot frames</h2><p>In the scans' convention "
    << ToString(f.convention)
    << ": tool, the sensor in the flange (the robot's tool frame); plate, the plate in the "
       "robot base (its user frame, work object or base).</p><table><tr><th></th>";
  for (int i = 0; i < n; ++i) h << "<th>" << PoseNumberName(f.convention, i) << "</th>";
  h << "</tr>";
  for (const auto& [label, frame] :
       {std::pair<const char*, const RobotFrame*>{"tool", &f.tool}, {"plate", &f.plate}}) {
    h << "<tr><td>" << label << "</td>";
    for (int i = 0; i < n; ++i) h << "<td>" << Num(frame->numbers[i], "%.6f") << "</td>";
    h << "</tr><tr><td>std</td>";
    for (int i = 0; i < n; ++i) h << "<td>" << Num(frame->std[i], "%.3g") << "</td>";
    h << "</tr>";
  }
  h << "</table><pre>";
  for (const std::string& line : ControllerLines(f)) h << Escape(line) << "\n";
  h << "</pre></section>\n";
}

void Histogram(std::ostringstream& h, const ReportData& d) {
  const DeviationStats& s = d.stats;
  h << "<section id=\"histogram\"><h2>Deviations</h2>";
  if (s.counts.empty()) {
    h << "<p>No accepted point.</p></section>\n";
    return;
  }
  const int W = 640, H = 260, left = 50, bottom = 30;
  const size_t peak = *std::max_element(s.counts.begin(), s.counts.end());
  const double bw = static_cast<double>(W - left - 10) / s.counts.size();
  h << "<p>" << s.points << " accepted points: mean " << Num(1000 * s.mean, "%.2f")
    << " &micro;m, std " << Num(1000 * s.std, "%.2f") << " &micro;m, skewness "
    << Num(s.skewness, "%.3f") << ", kurtosis " << Num(s.kurtosis, "%.3f")
    << " (a Gaussian: 0 and 3).</p><svg width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 "
    << W << " " << H << "\">";
  for (size_t b = 0; b < s.counts.size(); ++b) {
    const double hh =
        (H - bottom - 10) * static_cast<double>(s.counts[b]) / std::max<size_t>(1, peak);
    h << "<rect x=\"" << Num(left + b * bw, "%.2f") << "\" y=\"" << Num(H - bottom - hh, "%.2f")
      << "\" width=\"" << Num(bw * 0.95, "%.2f") << "\" height=\"" << Num(hh, "%.2f")
      << "\" fill=\"#4575b4\"/>";
  }
  // The Gaussian of the same mean, std and count.
  h << "<polyline fill=\"none\" stroke=\"#d73027\" stroke-width=\"1.5\" points=\"";
  for (size_t b = 0; b < s.counts.size(); ++b) {
    const double x = s.bin_low + (b + 0.5) * s.bin_width;
    const double z = (x - s.mean) / s.std;
    const double expected = s.points * s.bin_width * std::exp(-0.5 * z * z) /
                            (s.std * std::sqrt(2.0 * 3.14159265358979));
    const double hh = (H - bottom - 10) * expected / std::max<size_t>(1, peak);
    h << Num(left + (b + 0.5) * bw, "%.2f") << "," << Num(H - bottom - hh, "%.2f") << " ";
  }
  h << "\"/>";
  for (int t = -4; t <= 4; ++t) {
    const double x = left + (t + 4) / 8.0 * (W - left - 10);
    h << "<text x=\"" << Num(x, "%.1f") << "\" y=\"" << H - 10
      << "\" font-size=\"11\" text-anchor=\"middle\">" << Num(1000 * (s.mean + t * s.std), "%.0f")
      << "</text>";
  }
  h << "<text x=\"" << W / 2 << "\" y=\"" << H << "\" font-size=\"11\" text-anchor=\"middle\">"
    << "deviation e (&micro;m)</text></svg></section>\n";
}

// `id`: the gradient's, unique in the page.
void ColourBar(std::ostringstream& h, double scale_mm, const std::string& id) {
  h << "<svg width=\"460\" height=\"44\" viewBox=\"0 0 460 44\"><defs><linearGradient "
       "id=\""
    << id << "\">";
  for (int k = 0; k <= 10; ++k) {
    h << "<stop offset=\"" << k * 10 << "%\" stop-color=\"" << Rgb(Diverging(k / 5.0 - 1.0))
      << "\"/>";
  }
  h << "</linearGradient></defs><rect x=\"10\" y=\"4\" width=\"400\" height=\"16\" "
       "fill=\"url(#"
    << id << ")\" stroke=\"#888\"/>";
  for (int k = 0; k <= 4; ++k) {
    h << "<text x=\"" << 10 + k * 100 << "\" y=\"36\" font-size=\"11\" text-anchor=\"middle\">"
      << Num(1000 * scale_mm * (k / 2.0 - 1.0), "%.0f") << "</text>";
  }
  h << "<text x=\"428\" y=\"36\" font-size=\"11\">&micro;m</text></svg>";
}

void DevMap(std::ostringstream& h, const ReportData& d) {
  const DeviationMap& m = d.map;
  const double scale = ColourScaleMm(d);
  h << "<section id=\"deviation-map\"><h2>Deviation map</h2><p>Mean deviation per "
    << Num(m.cell_mm) << " &times; " << Num(m.cell_mm) << " mm cell of the plate (" << m.nx
    << " &times; " << m.ny << " cells from X_R = " << Num(m.x0) << ", Y_R = " << Num(m.y0)
    << " mm; X_R to the right, Y_R up; grey: no point). "
    << "Grooves that stand out mean a model error; a uniform speckle is noise.</p>";
  if (m.nx > 0 && m.ny > 0) {
    std::vector<uint8_t> rgba(static_cast<size_t>(m.nx) * m.ny * 4);
    for (int iy = 0; iy < m.ny; ++iy) {
      for (int ix = 0; ix < m.nx; ++ix) {
        const double v = m.At(ix, iy);
        uint8_t* px = &rgba[(static_cast<size_t>(m.ny - 1 - iy) * m.nx + ix) * 4];
        if (std::isnan(v)) {
          px[0] = px[1] = px[2] = 200;
        } else {
          const auto c = Diverging(v / scale);
          px[0] = c[0];
          px[1] = c[1];
          px[2] = c[2];
        }
        px[3] = 255;
      }
    }
    h << PngImage(rgba, m.nx, m.ny, "deviation map", std::min(960, 6 * m.nx)) << "<br>";
    ColourBar(h, scale, "dev-map");
  }
  h << "</section>\n";
}

// One quantity's binned mean deviation (solver/report_data.h) as points with error bars of
// +-2 standard errors, in um, with the zero line.
// `whole`: the bins are whole numbers (scans), each labelled.
void BinnedPlot(std::ostringstream& h, const BinnedDeviation& b, const std::string& xlabel,
                bool whole = false) {
  const int W = 640, H = 200, left = 56, bottom = 34, top = 10, right = 10;
  double ymax = 1e-3;  // mm
  for (size_t k = 0; k < b.count.size(); ++k) {
    if (b.count[k] < 2) continue;
    ymax = std::max(ymax, std::abs(b.mean[k]) + 2.0 * b.std[k] / std::sqrt(b.count[k]));
  }
  ymax *= 1.1;
  const int n = static_cast<int>(b.count.size());
  auto X = [&](double k) { return left + (W - left - right) * (k + 0.5) / n; };
  auto Y = [&](double e) { return top + (H - top - bottom) * (0.5 - 0.5 * e / ymax); };
  h << "<svg width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W << " " << H
    << "\"><line x1=\"" << left << "\" x2=\"" << W - right << "\" y1=\"" << Num(Y(0), "%.1f")
    << "\" y2=\"" << Num(Y(0), "%.1f") << "\" stroke=\"#888\"/>";
  std::string line;
  for (int k = 0; k < n; ++k) {
    if (b.count[k] < 2) continue;
    const double se = b.std[k] / std::sqrt(static_cast<double>(b.count[k]));
    h << "<line x1=\"" << Num(X(k), "%.1f") << "\" x2=\"" << Num(X(k), "%.1f") << "\" y1=\""
      << Num(Y(b.mean[k] - 2 * se), "%.1f") << "\" y2=\"" << Num(Y(b.mean[k] + 2 * se), "%.1f")
      << "\" stroke=\"#4575b4\"/>";
    line += Num(X(k), "%.1f") + "," + Num(Y(b.mean[k]), "%.1f") + " ";
  }
  h << "<polyline fill=\"none\" stroke=\"#d73027\" stroke-width=\"1.5\" points=\"" << line
    << "\"/>";
  const int ticks = whole ? n - 1 : 4;
  for (int k = 0; k <= ticks; ++k) {  // x ticks: bin centres, or 5 edges (inside the frame)
    const double at = whole ? X(k) : left + (W - left - right) * k / 4.0;
    const double x = whole ? b.x0 + (k + 0.5) * b.width : b.x0 + k * n * b.width / 4;
    const char* anchor = whole ? "middle" : k == 0 ? "start" : k == ticks ? "end" : "middle";
    h << "<text x=\"" << Num(at, "%.1f") << "\" y=\"" << H - bottom + 14
      << "\" font-size=\"11\" text-anchor=\"" << anchor << "\">" << Num(x, "%.4g") << "</text>";
  }
  h << "<text x=\"" << left - 4 << "\" y=\"" << top + 10
    << "\" font-size=\"11\" text-anchor=\"end\">" << Num(1000 * ymax, "%+.1f")
    << "</text><text x=\"" << left - 4 << "\" y=\"" << H - bottom
    << "\" font-size=\"11\" text-anchor=\"end\">" << Num(-1000 * ymax, "%+.1f")
    << "</text><text x=\"" << left - 4 << "\" y=\"" << Num(Y(0) + 4, "%.1f")
    << "\" font-size=\"11\" text-anchor=\"end\">0</text><text x=\"" << (W + left) / 2 << "\" y=\""
    << H - 4 << "\" font-size=\"11\" text-anchor=\"middle\">" << xlabel
    << "; mean deviation (&micro;m) &plusmn; 2 standard errors</text></svg>";
}

void Structure(std::ostringstream& h, const ReportData& d) {
  h << "<section id=\"structure\"><h2>Structure of the deviations</h2><p>The mean deviation "
       "of the accepted points in "
    << kStructureBins
    << " bins of where they were detected. Noise averages out: what remains beyond the error "
       "bars is the model's. A curve against the image column or row means a lens or "
       "triangulation error (a distortion term held at a wrong value, a principal point off); "
       "a trend with the stand-off, a scale error (f, L, &alpha;); a robot error shows between "
       "scans (below), not here.</p>";
  if (d.stats.points == 0) {
    h << "<p>No accepted point.</p></section>\n";
    return;
  }
  h << "<h3>Against the image column</h3>";
  BinnedPlot(h, d.by_u, d.sensor_xz ? "x along the line (mm)" : "image column u (px)");
  h << "<h3>Against the image row</h3>";
  BinnedPlot(h, d.by_v, d.sensor_xz ? "z, the range (mm)" : "image row v (px)");
  h << "<h3>Against the stand-off</h3>";
  BinnedPlot(h, d.by_range, "distance from the sensor's origin {S} (mm)");
  h << "</section>\n";
}

// Each scan's mean deviation (+-2 standard errors) and stand-off, then its cloud from above
// coloured by deviation: small multiples over the deviation map's area.
void PerScan(std::ostringstream& h, const ReportData& d) {
  h << "<section id=\"per-scan\"><h2>Per scan</h2><p>Each scan's accepted points: a robot "
       "pose error moves a whole scan, so it shows as a step between scans (a mean beyond the "
       "others' by more than its error bar) rather than as a pattern within one.</p>";
  const int n = static_cast<int>(d.per_scan.size());
  if (n == 0 || d.stats.points == 0) {
    h << "<p>No accepted point.</p></section>\n";
    return;
  }
  BinnedDeviation b;  // the scans as bins of their index
  b.x0 = -0.5;
  b.width = 1.0;
  for (const ScanDeviation& s : d.per_scan) {
    b.count.push_back(s.points);
    b.mean.push_back(s.mean);
    b.std.push_back(s.std);
  }
  BinnedPlot(h, b, "scan", true);
  // The clouds, one per scan, over the deviation map's area at 2 px per mm.
  const DeviationMap& m = d.map;
  const double scale = ColourScaleMm(d);
  const int px_per_mm = 2;
  const int W = std::max(1, static_cast<int>(m.nx * m.cell_mm * px_per_mm));
  const int H = std::max(1, static_cast<int>(m.ny * m.cell_mm * px_per_mm));
  std::vector<std::vector<uint8_t>> images(n, std::vector<uint8_t>(static_cast<size_t>(W) * H * 4));
  for (std::vector<uint8_t>& im : images) {
    for (size_t k = 0; k < im.size(); ++k) im[k] = (k % 4 == 3) ? 255 : 235;
  }
  for (size_t i = 0; i < d.points.size(); ++i) {
    const int x = static_cast<int>(std::floor((d.points[i].p[0] - m.x0) * px_per_mm));
    const int y = static_cast<int>(std::floor((d.points[i].p[1] - m.y0) * px_per_mm));
    if (x < 0 || y < 0 || x >= W || y >= H) continue;
    const auto c = d.accepted[i] ? Diverging(d.deviation[i] / scale)
                                 : std::array<uint8_t, 3>{0, 0, 0};  // beyond the gate
    for (int dy = 0; dy < 2 && y - dy >= 0; ++dy) {  // 2 x 2 px: visible when sparse
      for (int dx = 0; dx < 2 && x + dx < W; ++dx) {
        uint8_t* px =
            &images[d.points[i].scan][(static_cast<size_t>(H - 1 - (y - dy)) * W + x + dx) * 4];
        px[0] = c[0];
        px[1] = c[1];
        px[2] = c[2];
      }
    }
  }
  h << "<h3>The cloud of each scan, from above</h3><p>In the plate frame {R} over the deviation "
       "map's area (X_R to the right, Y_R up), coloured by deviation on the map's scale; black: "
       "beyond the gate.</p><div style=\"display:flex;flex-wrap:wrap;gap:8px\">";
  for (int s = 0; s < n; ++s) {
    h << "<figure style=\"margin:0\">"
      << PngImage(images[s], W, H, "scan " + std::to_string(s), std::min(300, 2 * W))
      << "<figcaption>scan " << s << ": mean " << Num(1000 * d.per_scan[s].mean, "%.1f")
      << " &micro;m</figcaption></figure>";
  }
  h << "</div>";
  ColourBar(h, scale, "dev-scans");
  h << "<table><tr><th>scan</th><th>points</th><th>mean (&micro;m)</th><th>std (&micro;m)</th>"
       "<th>stand-off (mm)</th></tr>";
  for (int s = 0; s < n; ++s) {
    const ScanDeviation& sd = d.per_scan[s];
    h << "<tr><td>" << s << "</td><td>" << sd.points << "</td><td>" << Num(1000 * sd.mean, "%.2f")
      << "</td><td>" << Num(1000 * sd.std, "%.2f") << "</td><td>" << Num(sd.range_mm, "%.1f")
      << "</td></tr>";
  }
  h << "</table>";
  h << "</section>\n";
}

// A 3D view of the cloud coloured by deviation: at most kCloudPoints points (every n-th) as
// base64 float32 positions and RGB bytes in the canvas's data attributes, drawn by an inline
// script (no network): drag to turn, wheel to zoom, the heights exaggerated by a slider. The
// script sets data-drawn to the number of points drawn (the report test reads it back).
constexpr size_t kCloudPoints = 20000;

void Cloud3d(std::ostringstream& h, const ReportData& d) {
  h << "<section id=\"cloud-3d\"><h2>The cloud in 3D</h2>";
  const DeviationMap& m = d.map;
  if (d.points.empty() || m.nx == 0) {
    h << "<p>No point.</p></section>\n";
    return;
  }
  const double scale = ColourScaleMm(d);
  const double cx = m.x0 + 0.5 * m.nx * m.cell_mm, cy = m.y0 + 0.5 * m.ny * m.cell_mm;
  const size_t stride = (d.points.size() + kCloudPoints - 1) / kCloudPoints;
  std::string xyz, rgb;
  size_t shown = 0;
  for (size_t i = 0; i < d.points.size(); i += stride) {
    const auto& p = d.points[i].p;
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
    const float f[3] = {static_cast<float>(p[0] - cx), static_cast<float>(p[1] - cy),
                        static_cast<float>(p[2])};
    xyz.append(reinterpret_cast<const char*>(f), sizeof(f));  // little-endian, as JS reads it
    const auto c =
        d.accepted[i] ? Diverging(d.deviation[i] / scale) : std::array<uint8_t, 3>{0, 0, 0};
    rgb.append(reinterpret_cast<const char*>(c.data()), 3);
    ++shown;
  }
  h << "<p>" << shown << " of the " << d.points.size() << " points (every " << stride
    << "th), in {R}, coloured by deviation on the map's scale (black: beyond the gate). Drag "
       "to turn, wheel to zoom. Heights &times; <input id=\"cloud3d-z\" type=\"range\" "
       "min=\"1\" max=\"20\" value=\"5\"> <span id=\"cloud3d-zv\">5</span>.</p>"
       "<canvas id=\"cloud3d\" width=\"900\" height=\"560\" style=\"border:1px solid #ccc;"
       "touch-action:none\" data-xyz=\""
    << Base64(xyz) << "\" data-rgb=\"" << Base64(rgb) << "\"></canvas>";
  ColourBar(h, scale, "dev-3d");
  h << R"JS(<script>
(function () {
  const c = document.getElementById('cloud3d'), g = c.getContext('2d');
  const zs = document.getElementById('cloud3d-z'), zv = document.getElementById('cloud3d-zv');
  function bytes(s) {
    const b = atob(s), u = new Uint8Array(b.length);
    for (let i = 0; i < b.length; i++) u[i] = b.charCodeAt(i);
    return u;
  }
  const P = new Float32Array(bytes(c.dataset.xyz).buffer), C = bytes(c.dataset.rgb);
  const n = C.length / 3, style = new Array(n), depth = new Float32Array(n);
  const X = new Float32Array(n), Y = new Float32Array(n), order = new Uint32Array(n);
  let r = 1;
  for (let i = 0; i < n; i++) {
    style[i] = 'rgb(' + C[3 * i] + ',' + C[3 * i + 1] + ',' + C[3 * i + 2] + ')';
    r = Math.max(r, Math.hypot(P[3 * i], P[3 * i + 1]));
  }
  let yaw = -0.5, pitch = 0.9, zoom = 1.3;
  function draw() {
    const ex = Number(zs.value), cy = Math.cos(yaw), sy = Math.sin(yaw);
    const cp = Math.cos(pitch), sp = Math.sin(pitch);
    const s = zoom * 0.48 * Math.min(c.width, c.height) / r;
    for (let i = 0; i < n; i++) {
      const x = P[3 * i], y = P[3 * i + 1], z = P[3 * i + 2] * ex;
      const x1 = cy * x - sy * y, y1 = sy * x + cy * y;  // yaw about Z_R
      X[i] = c.width / 2 + s * x1;
      Y[i] = c.height / 2 - s * (cp * y1 + sp * z);  // then tilt about the screen's x
      depth[i] = sp * y1 - cp * z;                   // larger: farther from the viewer
      order[i] = i;
    }
    order.sort((a, b) => depth[b] - depth[a]);
    g.fillStyle = '#fff';
    g.fillRect(0, 0, c.width, c.height);
    for (let k = 0; k < n; k++) {
      const i = order[k];
      g.fillStyle = style[i];
      g.fillRect(X[i] - 1, Y[i] - 1, 2, 2);
    }
    c.dataset.drawn = String(n);
  }
  let last = null;
  c.addEventListener('pointerdown', e => { last = [e.clientX, e.clientY]; c.setPointerCapture(e.pointerId); });
  c.addEventListener('pointerup', () => { last = null; });
  c.addEventListener('pointermove', e => {
    if (!last) return;
    yaw += 0.01 * (e.clientX - last[0]);
    pitch = Math.max(-1.57, Math.min(1.57, pitch + 0.01 * (e.clientY - last[1])));
    last = [e.clientX, e.clientY];
    draw();
  });
  c.addEventListener('wheel', e => { e.preventDefault(); zoom *= Math.exp(-0.001 * e.deltaY); draw(); });
  zs.addEventListener('input', () => { zv.textContent = zs.value; draw(); });
  draw();
})();
</script>)JS";
  h << "</section>\n";
}

void Convergence(std::ostringstream& h, const ResultRecord& r) {
  h << "<section id=\"convergence\"><h2>Convergence</h2>";
  std::vector<double> y;
  std::vector<int> stage;
  bool use_dev = true;
  for (const IterationRecord& it : r.history) use_dev = use_dev && std::isfinite(it.dev_mm);
  for (const IterationRecord& it : r.history) {
    y.push_back(use_dev ? it.dev_mm : it.cost);
    stage.push_back(it.stage);
  }
  if (y.size() < 2) {
    h << "<p>Fewer than two iterations recorded.</p></section>\n";
    return;
  }
  const int W = 640, H = 260, left = 60, bottom = 30;
  double lo = 1e300, hi = -1e300;
  for (double v : y) {
    if (v > 0 && std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (!(hi > lo)) hi = lo * 1.01 + 1e-12;
  const double llo = std::log10(lo), lhi = std::log10(hi);
  auto X = [&](size_t i) {
    return left + (W - left - 10) * static_cast<double>(i) / (y.size() - 1);
  };
  auto Y = [&](double v) {
    return 10 + (H - bottom - 10) * (lhi - std::log10(std::max(v, lo))) / (lhi - llo);
  };
  h << "<p>" << (use_dev ? "DEV (exact plate, over each stage's points)" : "Ceres cost")
    << " after every iteration, log scale; dashed lines: stage boundaries (coarse, then "
       "smooth stages of decreasing blend). The paper's Figure 11.</p><svg width=\""
    << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W << " " << H << "\">";
  for (size_t i = 1; i < stage.size(); ++i) {
    if (stage[i] != stage[i - 1]) {
      h << "<line x1=\"" << Num(X(i), "%.1f") << "\" x2=\"" << Num(X(i), "%.1f")
        << "\" y1=\"10\" y2=\"" << H - bottom << "\" stroke=\"#aaa\" stroke-dasharray=\"4\"/>";
    }
  }
  h << "<polyline fill=\"none\" stroke=\"#1a9850\" stroke-width=\"2\" points=\"";
  for (size_t i = 0; i < y.size(); ++i)
    h << Num(X(i), "%.1f") << "," << Num(Y(y[i]), "%.1f") << " ";
  h << "\"/><text x=\"5\" y=\"14\" font-size=\"11\">" << Num(hi, "%.4g")
    << "</text><text x=\"5\" y=\"" << H - bottom << "\" font-size=\"11\">" << Num(lo, "%.4g")
    << "</text><text x=\"" << W / 2 << "\" y=\"" << H - 8
    << "\" font-size=\"11\" text-anchor=\"middle\">iteration (" << y.size()
    << ")</text></svg></section>\n";
}

void Correlation(std::ostringstream& h, const ResultRecord& r) {
  h << "<section id=\"correlation\"><h2>Correlation of the parameters</h2>";
  if (!r.uncertainty.computed) {
    h << "<p>No covariance in this result.</p></section>\n";
    return;
  }
  const ResultRecord::Uncertainty& u = r.uncertainty;
  const int n = static_cast<int>(u.params.size()), cell = 26, left = 60, top = 60;
  const int W = left + n * cell + 10, H = top + n * cell + 10;
  h << "<p>From the " << ToString(u.std_is)
    << " covariance; red +1, blue &minus;1 (the paper's Figure 12).</p><svg width=\"" << W
    << "\" height=\"" << H << "\" viewBox=\"0 0 " << W << " " << H << "\">";
  for (int a = 0; a < n; ++a) {
    const char* name = ParamName(u.params[a]);
    h << "<text x=\"" << left - 4 << "\" y=\"" << top + a * cell + cell * 0.65
      << "\" font-size=\"10\" text-anchor=\"end\">" << name << "</text>";
    h << "<text x=\"" << left + a * cell + cell / 2 << "\" y=\"" << top - 6
      << "\" font-size=\"10\" text-anchor=\"start\" transform=\"rotate(-60 "
      << left + a * cell + cell / 2 << " " << top - 6 << ")\">" << name << "</text>";
    for (int b = 0; b < n; ++b) {
      const double rho = u.correlation(a, b);
      h << "<rect x=\"" << left + b * cell << "\" y=\"" << top + a * cell << "\" width=\"" << cell
        << "\" height=\"" << cell << "\" fill=\"" << Rgb(Diverging(rho)) << "\"><title>" << name
        << " / " << ParamName(u.params[b]) << ": " << Num(rho, "%.3f") << "</title></rect>";
    }
  }
  h << "</svg></section>\n";
}

void Gum(std::ostringstream& h, const ResultRecord& r) {
  h << "<section id=\"gum\"><h2>Uncertainty budget of a measured point (GUM)</h2>";
  const GumBudget& g = r.gum;
  if (!g.computed) {
    h << "<p>No budget in this result.</p></section>\n";
    return;
  }
  h << "<p>At the image centre (u " << Num(g.u_px) << ", v " << Num(g.v_px) << " px) of scan "
    << g.scan << ", profile " << g.profile << ". u_U " << Num(g.u_u_px, "%.3f") << " px, u_V "
    << Num(g.u_v_px, "%.3f") << " px"
    << (g.u_v_from_data
            ? (g.u_v_points > 0 ? " (the detection noise measured on the flat top, " +
                                      std::to_string(g.u_v_points) + " second differences)"
                                : " (the detection part of the residuals)")
            : " (set)")
    << (g.robot_arm ? "; robot: the arm model's error at the reference pose, and rigid "
                    : "; robot ")
    << Num(g.u_robot_mm) << " mm, " << Num(g.u_robot_deg) << "&deg;, jitter " << Num(g.u_jitter_mm)
    << " mm; transformation from the " << ToString(g.covariance_estimate)
    << " covariance. Standard uncertainties in mm (the paper's Table 4).</p>";
  h << "<table><tr><th>contribution</th><th>X_R</th><th>Y_R</th><th>Z_R</th><th>Euclidean</th></"
       "tr>";
  const std::pair<const char*, const std::array<double, 4>*> rows[] = {
      {"detection", &g.detection},
      {"robot", &g.robot},
      {"transformation", &g.transformation},
      {"stated (fixed parameters' u)", &g.stated},
      {"combined", &g.combined}};
  for (const auto& [row, v] : rows) {
    h << "<tr><td>" << row << "</td>";
    for (int a = 0; a < 4; ++a) h << "<td>" << Num((*v)[a], "%.4f") << "</td>";
    h << "</tr>";
  }
  h << "</table><h3>Sensitivity coefficients (Table A2)</h3><table><tr><th>of</th><th>dX_R</th>"
       "<th>dY_R</th><th>dZ_R</th></tr>";
  auto row = [&](const char* of, double x, double y, double z) {
    h << "<tr><td>" << of << "</td><td>" << Num(x, "%.4g") << "</td><td>" << Num(y, "%.4g")
      << "</td><td>" << Num(z, "%.4g") << "</td></tr>";
  };
  for (int i = 0; i < kNumParams; ++i) {
    row(ParamName(i), g.c_param[0][i], g.c_param[1][i], g.c_param[2][i]);
  }
  row("u", g.c_u[0], g.c_u[1], g.c_u[2]);
  row("v", g.c_v[0], g.c_v[1], g.c_v[2]);
  h << "</table></section>\n";
}

void IdentifiabilitySection(std::ostringstream& h, const ResultRecord& r) {
  h << "<section id=\"identifiability\"><h2>Identifiability</h2>";
  const ResultRecord::Uncertainty& u = r.uncertainty;
  if (!u.has_identifiability) {
    h << "<p>Not analysed in this result.</p></section>\n";
    return;
  }
  if (u.weak.empty()) {
    h << "<p>Every free parameter is determined by the data: no weak direction (singular "
         "values of the Jacobian with unit columns all above "
      << Num(r.configuration.uncertainty.weak_threshold) << " of the largest).</p>";
  } else {
    h << "<p class=\"bad\">The data cannot tell some parameters apart:</p><ul>";
    for (const WeakDirection& d : u.weak) {
      h << "<li>" << (d.null ? "unobservable" : "nearly unobservable")
        << " (relative singular value " << Num(d.relative, "%.2g") << "): ";
      bool first = true;
      for (const auto& [param, v] : d.components) {
        h << (first ? "" : ", ") << ParamName(param) << " " << Num(v, "%+.2f");
        first = false;
      }
      if (d.recommend_fix >= 0) h << " &mdash; <b>fix " << ParamName(d.recommend_fix) << "</b>";
      h << "</li>";
    }
    h << "</ul>";
  }
  h << "<p>" << u.correlated.size() << " pairs with |correlation| above "
    << Num(u.correlation_threshold) << (u.correlated.empty() ? "." : ":") << "</p>";
  if (!u.correlated.empty()) {
    h << "<table><tr><th>a</th><th>b</th><th>correlation</th></tr>";
    for (const CorrelatedPair& p : u.correlated) {
      h << "<tr><td>" << ParamName(p.a) << "</td><td>" << ParamName(p.b) << "</td><td>"
        << Num(p.rho, "%.4f") << "</td></tr>";
    }
    h << "</table>";
  }
  h << "</section>\n";
}

// The plan's predicted std against the std this calibration reports (lpcal report --plan).
void PlanSection(std::ostringstream& h, const ResultRecord& r, const PlanRecord& plan,
                 const std::string& plan_path) {
  h << "<section id=\"plan\"><h2>Plan against result</h2><p>Predicted before scanning by "
       "<code>lpcal plan</code> ("
    << Escape(plan_path) << ": detection noise " << Num(plan.sigma_v_px, "%.3g") << " px, robot "
    << Num(plan.u_robot_mm, "%.3g") << " mm, " << Num(plan.u_robot_deg, "%.3g")
    << "&deg; per scan) against the std this calibration "
       "reports. A ratio far from 1 says the cell, the noise or the robot differs from what "
       "the plan assumed (docs/plan-and-verify.md).</p>";
  h << "<table><tr><th>parameter</th><th>unit</th><th>predicted</th><th>achieved</th>"
       "<th>achieved / predicted</th></tr>";
  for (int i = 0; i < kNumParams; ++i) {
    const double predicted = plan.predicted_std[i], achieved = r.std[i];
    if (std::isnan(predicted) && std::isnan(achieved)) continue;
    const double ratio = achieved / predicted;
    const bool far = std::isfinite(ratio) && (ratio > 1.5 || ratio < 1.0 / 1.5);
    h << "<tr><td>" << ParamName(i) << "</td><td>" << ParamTable()[i].unit << "</td><td>"
      << Num(predicted, "%.3g") << "</td><td>" << Num(achieved, "%.3g") << "</td><td"
      << (far ? " class=\"bad\"" : "") << ">" << Num(ratio, "%.3g") << "</td></tr>";
  }
  h << "</table><p>DEV: expected " << Num(plan.expected_dev_mm, "%.4f")
    << " mm (at the true "
       "parameters), achieved "
    << Num(r.dev_mm, "%.4f") << " mm.</p></section>\n";
}

}  // namespace

double ColourScaleMm(const ReportData& data) { return std::max(1e-3, 3.0 * data.stats.std); }

std::string ReportHtml(const ReportInputs& in) {
  const ResultRecord& r = *in.result;
  const ReportData& d = *in.data;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>lpcal "
       "calibration report</title>"
    << HtmlStyle() << "</head><body>\n<h1>lpcal calibration report</h1><p>Result "
    << Escape(in.result_path) << ", scans " << Escape(in.scans_path);
  if (!r.lpcal_version.empty()) {
    h << "; lpcal " << Escape(r.lpcal_version) << " (" << Escape(r.git_revision) << ")";
  }
  h << ".</p>\n";
  Summary(h, r, d);
  Parameters(h, r, in.truth);
  RobotFramesSection(h, r);
  Histogram(h, d);
  DevMap(h, d);
  Structure(h, d);
  PerScan(h, d);
  Cloud3d(h, d);
  Convergence(h, r);
  Correlation(h, r);
  Gum(h, r);
  IdentifiabilitySection(h, r);
  if (in.plan) PlanSection(h, r, *in.plan, in.plan_path);
  h << "</body></html>\n";
  return h.str();
}

void WriteReportHtml(const ReportInputs& inputs, const std::string& path) {
  const std::string html = ReportHtml(inputs);
  WriteFileAtomically(path, [&](std::ostream& out) { out << html; });
}

void WriteDeviationPly(const ReportData& data, const std::string& path) {
  const double scale = ColourScaleMm(data);
  std::vector<PlyPoint> ply;
  ply.reserve(data.points.size());
  for (size_t i = 0; i < data.points.size(); ++i) {
    const auto& p = data.points[i];
    const auto c = data.accepted[i] ? Diverging(data.deviation[i] / scale)
                                    : std::array<uint8_t, 3>{0, 0, 0};  // beyond the gate
    ply.push_back({static_cast<float>(p.p[0]), static_cast<float>(p.p[1]),
                   static_cast<float>(p.p[2]), c[0], c[1], c[2],
                   static_cast<uint8_t>(p.scan & 0xff)});
  }
  char comment[160];
  std::snprintf(comment, sizeof(comment),
                "lpcal report: plate frame, mm; colour = deviation, blue -%.1f um .. red +%.1f "
                "um, black beyond the gate",
                1000 * scale, 1000 * scale);
  WritePly(ply, path, comment);
}

}  // namespace lpcal
