#include "solver/pose_readings.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "solver/calibrate.h"

namespace lpcal {

namespace {

constexpr double kMargin = 3.0;

ReadingFit QuickFit(const ScanSet& scans, const std::vector<std::string>& names,
                    const CalibrationOptions& quick) {
  ReadingFit fit;
  fit.names = names;
  const CalibrationResult r = Calibrate(scans, quick);
  fit.converged = r.converged;
  fit.dev_mm = r.points_accepted > 0 ? r.dev_mm : std::nan("");
  fit.gated_out =
      r.points_accepted > 0 ? static_cast<double>(r.points_rejected) / r.points_used : 1.0;
  if (!r.converged && !r.warnings.empty()) fit.reason = r.warnings.front();
  return fit;
}

std::string Describe(const ReadingFit& f) {
  std::ostringstream s;
  s << std::setprecision(3);
  if (!std::isfinite(f.dev_mm)) {
    s << "no point fitted";
  } else {
    s << "DEV " << f.dev_mm << " mm, " << 100.0 * f.gated_out << " % gated out"
      << (f.converged ? "" : ", not converged");
  }
  return s.str();
}

std::string Names(const std::vector<std::string>& names) {
  std::string s = "\"" + names.front() + "\"";
  if (names.size() > 1) {
    s += " (read alike: ";
    for (size_t i = 1; i < names.size(); ++i) s += (i > 1 ? ", " : "") + names[i];
    s += ")";
  }
  return s;
}

}  // namespace

double ReadingFit::Quality() const {
  return std::isfinite(dev_mm) && gated_out <= 0.05 ? dev_mm
                                                    : std::numeric_limits<double>::infinity();
}

PoseConventionVerdict JudgePoseReadings(const ScanSet& scans,
                                        const std::vector<PoseReading>& others,
                                        const CalibrationOptions& options) {
  CalibrationOptions quick = options;
  // Every 8th column of the configuration's reduction, at least 60 columns per profile left:
  // every profile stays (the coarse stages take every 16th of them already).
  const int dN = std::max(1, options.reduction.dN);
  quick.reduction.dN = dN * std::clamp(scans.width / (60 * dN), 1, 8);
  quick.uncertainty.enabled = false;
  quick.lm.dev_every_iteration = false;
  // One plan per reading: the retry (lm_calibration.h) would double the time of every wrong
  // reading, and the verdict's margins were measured without it.
  quick.lm.retry_with_hand_eye_rotation_held = false;
  quick.fallback_to_auto_start = false;

  PoseConventionVerdict verdict;
  verdict.stated = QuickFit(scans, {scans.pose_convention}, quick);
  if (others.empty()) return verdict;
  ScanSet alternative = scans;
  const ReadingFit* best = nullptr;
  for (const PoseReading& reading : others) {
    for (size_t k = 0; k < alternative.scans.size(); ++k) {
      alternative.scans[k].base_from_flange = reading.base_from_flange[k];
    }
    verdict.others.push_back(QuickFit(alternative, reading.names, quick));
  }
  for (const ReadingFit& f : verdict.others) {
    if (!best || f.Quality() < best->Quality()) best = &f;
  }
  // The best reading must fit, and fit kMargin times better than the stated one and than
  // every other (header).
  if (!std::isfinite(best->Quality())) return verdict;
  double next = verdict.stated.Quality();
  for (const ReadingFit& f : verdict.others) {
    if (&f != best) next = std::min(next, f.Quality());
  }
  if (!(kMargin * best->Quality() <= next)) return verdict;
  std::ostringstream m;
  m << "the robot poses fit the plate when read as " << Names(best->names)
    << " (quick fit: " << Describe(*best) << ") but not as the stated \"" << scans.pose_convention
    << "\" (" << Describe(verdict.stated)
    << "): the file's pose_convention is likely wrong; set it to \"" << best->names.front()
    << "\" if that is how the robot controller gives its poses (docs/formats.md, robot pose "
       "conventions)";
  verdict.message = m.str();
  return verdict;
}

}  // namespace lpcal
