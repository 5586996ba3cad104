#include "io/benchmark_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include "io/atomic_file.h"
#include "io/config_io.h"
#include "io/result_io.h"

namespace lpcal {

using ojson = nlohmann::ordered_json;

namespace {

std::string FactorName(const ReductionOptions& r) {
  return std::to_string(r.dN) + "x" + std::to_string(r.dM);
}

ojson ParamsObject(const ParamVector& v) {
  ojson o = ojson::object();
  for (int i = 0; i < kNumParams; ++i) o[ParamName(i)] = v[i];
  return o;
}

}  // namespace

ojson BenchmarkReportToJson(const BenchmarkReport& report, const std::string& scans_path,
                            const std::string& config_path, const std::string& command) {
  const BenchmarkOptions& o = report.options;
  ojson j;
  j["format"] = kBenchFormat;
  ojson factors = ojson::array();
  for (const ReductionOptions& r : o.reductions) factors.push_back(FactorName(r));
  ojson methods = ojson::array();
  for (const SolverMethod m : o.methods) methods.push_back(ToString(m));
  j["options"] = {{"reductions", factors},
                  {"methods", methods},
                  {"repetitions", o.repetitions},
                  {"rotation_spread_deg", o.rotation_spread_deg},
                  {"translation_spread_mm", o.translation_spread_mm},
                  {"seed", o.seed}};
  j["points_in_data"] = report.points_in_data;
  ojson summaries = ojson::array();
  for (const BenchmarkSummary& s : report.summaries) {
    ojson e = {{"method", ToString(s.method)},
               {"reduction", FactorName(s.reduction)},
               {"points_used", s.points_used},
               {"runs", s.runs},
               {"converged", s.converged},
               {"median_seconds", NumberOrNull(s.median_seconds)},
               {"median_evaluations", NumberOrNull(s.median_evaluations)},
               {"median_dev_full_mm", NumberOrNull(s.median_dev_full_mm)},
               {"max_dev_full_mm", NumberOrNull(s.max_dev_full_mm)},
               {"spread_hand_eye",
                {{"translation_mm", NumberOrNull(s.hand_eye.translation_mm)},
                 {"rotation_deg", NumberOrNull(s.hand_eye.rotation_deg)}}},
               {"spread_plate",
                {{"translation_mm", NumberOrNull(s.plate.translation_mm)},
                 {"rotation_deg", NumberOrNull(s.plate.rotation_deg)}}}};
    if (report.has_truth) {
      e["max_hand_eye_translation_error_mm"] = s.max_hand_eye_translation_error_mm;
      e["max_hand_eye_rotation_error_deg"] = s.max_hand_eye_rotation_error_deg;
    }
    const BenchmarkSummary* lm = FindSummary(report, SolverMethod::kLm, s.reduction);
    if (s.method != SolverMethod::kLm && lm && lm->median_seconds > 0.0) {
      e["time_ratio_to_lm"] = NumberOrNull(s.median_seconds / lm->median_seconds);
    }
    summaries.push_back(e);
  }
  j["summaries"] = summaries;
  ojson runs = ojson::array();
  for (const BenchmarkRun& r : report.runs) {
    ojson e = {{"method", ToString(r.method)},
               {"reduction", FactorName(r.reduction)},
               {"repetition", r.repetition},
               {"converged", r.converged},
               {"warnings", r.warnings},
               {"kept_attempt", r.kept_attempt},
               {"seconds", r.seconds},
               {"seconds_solve", r.seconds_solve},
               {"evaluations", r.evaluations},
               {"jacobian_evaluations", r.jacobian_evaluations},
               {"iterations", r.iterations},
               {"points_used", r.points_used},
               {"dev_mm", NumberOrNull(r.dev_mm)},
               {"dev_full_mm", NumberOrNull(r.dev_full_mm)},
               {"start", ParamsObject(r.start)},
               {"values", ParamsObject(r.values)}};
    if (report.has_truth) {
      ParamVector err{};
      for (int i = 0; i < kNumParams; ++i) err[i] = r.values[i] - report.truth[i];
      e["error"] = ParamsObject(err);
    }
    runs.push_back(e);
  }
  j["runs"] = runs;
  if (report.has_truth) j["truth"] = ParamsObject(report.truth);
  j["provenance"] = {{"lpcal_version", LpcalVersion()},
                     {"git_revision", LpcalGitRevision()},
                     {"scans", scans_path},
                     {"config", config_path},
                     {"command", command}};
  j["seconds_total"] = report.seconds_total;
  return j;
}

namespace {

struct Series {
  std::string label, color;
  std::vector<double> y;  // per factor (NaN: no bar)
};

// One panel of grouped bars: a group per factor, a bar per series.
void Panel(std::ostringstream& svg, double top, const std::string& title,
           const std::vector<std::string>& factors, const std::vector<Series>& series,
           bool log_scale, const char* format) {
  const double left = 80, width = 640, height = 190;
  double ymax = 0.0, ymin = 1e300;
  for (const Series& s : series) {
    for (double v : s.y) {
      if (std::isfinite(v) && v > 0.0) ymax = std::max(ymax, v), ymin = std::min(ymin, v);
    }
  }
  if (!(ymax > 0.0)) ymax = 1.0, ymin = 0.1;
  double lo = 0.0, hi = ymax * 1.15;
  if (log_scale) {
    lo = std::pow(10.0, std::floor(std::log10(ymin)));
    hi = std::pow(10.0, std::ceil(std::log10(ymax * 1.01)));
  }
  auto ypos = [&](double v) {
    const double f = log_scale
                         ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo))
                         : (v - lo) / (hi - lo);
    return top + height * (1.0 - std::clamp(f, 0.0, 1.0));
  };
  svg << "<text x='" << left << "' y='" << top - 8 << "' font-size='14'>" << title << "</text>\n";
  svg << "<rect x='" << left << "' y='" << top << "' width='" << width << "' height='" << height
      << "' fill='none' stroke='#444'/>\n";
  // Axis ticks.
  std::vector<double> ticks;
  if (log_scale) {
    for (double t = lo; t <= hi * 1.0001; t *= 10.0) ticks.push_back(t);
  } else {
    for (int k = 0; k <= 4; ++k) ticks.push_back(lo + (hi - lo) * k / 4.0);
  }
  for (double t : ticks) {
    char label[32];
    std::snprintf(label, sizeof(label), format, t);
    svg << "<line x1='" << left - 4 << "' x2='" << left + width << "' y1='" << ypos(t) << "' y2='"
        << ypos(t) << "' stroke='#ddd'/>\n";
    svg << "<text x='" << left - 6 << "' y='" << ypos(t) + 4
        << "' font-size='11' text-anchor='end'>" << label << "</text>\n";
  }
  const double group = width / factors.size();
  const double bar = group * 0.8 / std::max<size_t>(1, series.size());
  for (size_t f = 0; f < factors.size(); ++f) {
    const double gx = left + f * group + group * 0.1;
    svg << "<text x='" << left + (f + 0.5) * group << "' y='" << top + height + 16
        << "' font-size='12' text-anchor='middle'>" << factors[f] << "</text>\n";
    for (size_t s = 0; s < series.size(); ++s) {
      const double v = series[s].y[f];
      if (!std::isfinite(v) || (log_scale && v <= 0.0)) continue;
      const double y = ypos(v);
      svg << "<rect x='" << gx + s * bar << "' y='" << y << "' width='" << bar * 0.9 << "' height='"
          << top + height - y << "' fill='" << series[s].color << "'><title>" << series[s].label
          << " " << factors[f] << ": " << v << "</title></rect>\n";
    }
  }
}

}  // namespace

std::string BenchmarkPlotSvg(const BenchmarkReport& report) {
  const std::vector<std::string> colors = {"#1f5fbf", "#d03030", "#7fa7e6", "#f09a9a"};
  std::vector<std::string> factors;
  for (const ReductionOptions& r : report.options.reductions) factors.push_back(FactorName(r));
  auto collect = [&](SolverMethod method, auto value) {
    std::vector<double> y;
    for (const ReductionOptions& r : report.options.reductions) {
      const BenchmarkSummary* s = FindSummary(report, method, r);
      y.push_back(s ? value(*s) : std::nan(""));
    }
    return y;
  };
  std::vector<Series> translation, rotation, time;
  size_t c = 0;
  for (const SolverMethod method : report.options.methods) {
    const std::string m = ToString(method);
    translation.push_back(
        {m + " S-Z", colors[c % 4],
         collect(method, [](const BenchmarkSummary& s) { return s.hand_eye.translation_mm; })});
    translation.push_back(
        {m + " B-R", colors[(c + 2) % 4],
         collect(method, [](const BenchmarkSummary& s) { return s.plate.translation_mm; })});
    rotation.push_back({m + " S-Z", colors[c % 4], collect(method, [](const BenchmarkSummary& s) {
                          return s.hand_eye.rotation_deg;
                        })});
    rotation.push_back(
        {m + " B-R", colors[(c + 2) % 4],
         collect(method, [](const BenchmarkSummary& s) { return s.plate.rotation_deg; })});
    time.push_back({m, colors[c % 4],
                    collect(method, [](const BenchmarkSummary& s) { return s.median_seconds; })});
    ++c;
  }
  std::ostringstream svg;
  const double height = 3 * 250 + 90;
  svg << "<?xml version='1.0' encoding='UTF-8'?>\n"
      << "<svg xmlns='http://www.w3.org/2000/svg' width='760' height='" << height
      << "' font-family='sans-serif'>\n<rect width='100%' height='100%' fill='white'/>\n";
  Panel(svg, 40, "Spread of the extrinsic translations, sqrt(sX² + sY² + sZ²) [mm]", factors,
        translation, false, "%.3f");
  Panel(svg, 290, "Spread of the extrinsic rotations [deg]", factors, rotation, false, "%.4f");
  Panel(svg, 540, "Median wall time per calibration [s] (log scale)", factors, time, true, "%g");
  // Legend.
  double x = 80;
  const double y = 540 + 190 + 40;
  for (const Series& s : translation) {
    svg << "<rect x='" << x << "' y='" << y - 10 << "' width='12' height='12' fill='" << s.color
        << "'/><text x='" << x + 16 << "' y='" << y << "' font-size='12'>" << s.label
        << "</text>\n";
    x += 130;
  }
  svg << "<text x='80' y='" << y + 22 << "' font-size='11'>" << report.options.repetitions
      << " starts per factor (hand-eye ±" << report.options.rotation_spread_deg << "°, ±"
      << report.options.translation_spread_mm << " mm, seed " << report.options.seed
      << "); reduction factor dN x dM</text>\n";
  svg << "</svg>\n";
  return svg.str();
}

void WriteBenchmarkFiles(const BenchmarkReport& report, const std::string& scans_path,
                         const std::string& config_path, const std::string& command,
                         const std::string& json_path, const std::string& svg_path) {
  WriteJsonFile(BenchmarkReportToJson(report, scans_path, config_path, command), json_path);
  const std::string svg = BenchmarkPlotSvg(report);
  WriteFileAtomically(svg_path, [&](std::ostream& out) { out << svg; });
}

}  // namespace lpcal
