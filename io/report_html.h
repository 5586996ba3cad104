// The calibration report: one self-contained HTML file (inline SVG, PNG data: URIs and one
// inline script for the 3D view; nothing from the network), from a result (io/result_io.h's
// ResultRecord: lpcal-result/1 read back typed) and the deviations of its scans
// (solver/report_data.h). Sections, each an element with the id given:
//   summary          status, DEV, points, warnings
//   parameters       initial, final, std (the result's estimate and both estimates), free,
//                    truth and error when known
//   histogram        the deviations with a Gaussian of the same mean and std; skewness, kurtosis
//   deviation-map    the mean deviation on the result's grid, diverging colours, its scale
//   structure        the mean deviation against the image column u, the row v and the
//                    stand-off, with +-2 standard errors (lens-model errors show as curves)
//   per-scan         each scan's mean deviation and stand-off (robot errors show as steps)
//                    and its cloud from above coloured by deviation (small multiples)
//   cloud-3d         the cloud in {R}, coloured by deviation, turned and zoomed by the mouse
//   convergence      DEV (or the cost) against iteration, stage boundaries marked (Figure 11)
//   correlation      the correlation matrix as a heat map (Figure 12)
//   gum              the GUM budget (Table 4) and the sensitivity coefficients (Table A2)
//   identifiability  weak directions, correlated pairs, what to fix
//   plan             (with a plan) its predicted std against the achieved, and the DEV
// And the cloud as a PLY coloured by deviation (same colour scale as the map).
#ifndef LPCAL_IO_REPORT_HTML_H_
#define LPCAL_IO_REPORT_HTML_H_

#include <string>

#include "io/plan_io.h"
#include "io/result_io.h"
#include "model/parameters.h"
#include "solver/report_data.h"

namespace lpcal {

struct ReportInputs {
  const ResultRecord* result = nullptr;
  const ReportData* data = nullptr;
  const ParamVector* truth = nullptr;  // optional
  const PlanRecord* plan = nullptr;    // optional: lpcal plan's prediction (io/plan_io.h)
  std::string result_path, scans_path, plan_path;
};

// The deviation that maps to the ends of the colour scale: 3 x the std of the accepted
// deviations (at least 1 um).
double ColourScaleMm(const ReportData& data);

std::string ReportHtml(const ReportInputs& inputs);
// Atomically (io/atomic_file.h).
void WriteReportHtml(const ReportInputs& inputs, const std::string& path);
void WriteDeviationPly(const ReportData& data, const std::string& path);

}  // namespace lpcal

#endif  // LPCAL_IO_REPORT_HTML_H_
