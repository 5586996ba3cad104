#include "solver/pitch_shift.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "model/transform_chain.h"

namespace lpcal {

bool PitchShiftApplies(const ParamFlags& free) {
  return free[kPlateOffset + 0] && free[kPlateOffset + 1] && free[kPlateOffset + 2];
}

std::string PitchShiftResult::Describe() const {
  std::ostringstream s;
  s << "plate shift (" << shift_x << ", " << shift_y << ") pitches: share beyond the cap "
    << score_best << " against " << score_current << " in place, over " << points << " points";
  if (ambiguous) s << " (ambiguous: another shift scores within the margin)";
  return s.str();
}

PitchShiftResult SearchPitchShifts(const Observations& obs, const ParamVector& values,
                                   const PlateGeometry& plate, const PitchShiftOptions& options,
                                   int threads) {
  PitchShiftResult result;
  if (obs.profiles.empty() || obs.NumPoints() == 0) return result;
  result.searched = true;
  const size_t stride =
      std::max<size_t>(1, (obs.NumPoints() + options.max_points - 1) / options.max_points);
  // Plate-frame points of every stride-th profile, computed once.
  std::vector<size_t> chosen;
  for (size_t k = 0; k < obs.profiles.size(); k += stride) chosen.push_back(k);
  std::vector<size_t> offset(chosen.size() + 1, 0);
  for (size_t j = 0; j < chosen.size(); ++j) {
    const ProfileObservation& po = obs.profiles[chosen[j]];
    offset[j + 1] = offset[j] + (po.end - po.begin);
  }
  std::vector<std::array<double, 3>> points(offset.back());
  const double* intr = values.data() + kIntrinsicOffset;
  const double* he = values.data() + kHandEyeOffset;
  const double* pl = values.data() + kPlateOffset;
  const SensorTrig<double> trig = SensorTrigOf(intr);
  ParallelFor(chosen.size(), threads, [&](size_t begin, size_t end) {
    for (size_t j = begin; j < end; ++j) {
      const ProfileObservation& po = obs.profiles[chosen[j]];
      const Rigid3<double> plate_from_sensor = PlateFromSensor(he, pl, po.base_from_flange);
      std::array<double, 3>* out = points.data() + offset[j];
      for (uint32_t i = po.begin; i < po.end; ++i, ++out) {
        double p[3];
        SensorPointOf(obs.sensor_xz, intr, trig, obs.A(i), obs.v[i], p);
        Apply(plate_from_sensor, p, out->data());
      }
    }
  });
  result.points = points.size();
  const int m = std::max(0, options.max_shift);
  const int side = 2 * m + 1;
  const double cap2 = options.cap_mm * options.cap_mm;
  const GrooveTable table(plate);
  // S(i, j) / (N c^2) of shift c over every `every`-th point.
  auto score_of = [&](size_t c, size_t every) {
    const double dx = (static_cast<int>(c) % side - m) * plate.pitch;
    const double dy = (static_cast<int>(c) / side - m) * plate.pitch;
    double s = 0.0;
    size_t n = 0;
    for (size_t k = 0; k < points.size(); k += every, ++n) {
      const std::array<double, 3>& p = points[k];
      const double x = p[0] - dx, y = p[1] - dy;  // the point in the shifted plate's frame
      if (!plate.Contains(x, y)) {
        s += cap2;
        continue;
      }
      const double e = ExactPlateHeight(plate, table, x, y) - p[2];
      s += std::min(e * e, cap2);
    }
    return s / (cap2 * static_cast<double>(n));
  };
  // Two passes (the header): every shift over every kCoarseEvery-th point, then over all of
  // them the place itself and each shift within kCoarseMargin of the coarse best; the others
  // cannot be the best nor within min_gain of it, and keep +infinity.
  const size_t n_shifts = static_cast<size_t>(side * side);
  const size_t here = static_cast<size_t>(m * side + m);
  std::vector<double> coarse(n_shifts, 0.0);
  const bool two_pass = points.size() / kCoarseEvery >= options.min_coarse_points;
  if (two_pass) {
    ParallelFor(n_shifts, threads, [&](size_t begin, size_t end) {
      for (size_t c = begin; c < end; ++c) coarse[c] = score_of(c, kCoarseEvery);
    });
  }
  const double coarse_best = *std::min_element(coarse.begin(), coarse.end());
  std::vector<size_t> candidates;
  for (size_t c = 0; c < n_shifts; ++c) {
    if (!two_pass || c == here ||
        coarse[c] <= coarse_best + std::max(kCoarseMargin, 5.0 * options.min_gain)) {
      candidates.push_back(c);
    }
  }
  std::vector<double> score(n_shifts, std::numeric_limits<double>::infinity());
  ParallelFor(candidates.size(), threads, [&](size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) score[candidates[k]] = score_of(candidates[k], 1);
  });
  result.score_current = score[here];
  result.shifts_scored = candidates.size();
  size_t best = here;
  for (size_t c = 0; c < score.size(); ++c) {
    if (score[c] < score[best]) best = c;
  }
  if (score[here] - score[best] < options.min_gain ||
      score[best] > options.max_ratio * score[here]) {
    best = here;  // a tie, or no clearly better place, keeps the place
  }
  result.score_best = score[best];
  result.shift_x = static_cast<int>(best) % side - m;
  result.shift_y = static_cast<int>(best) / side - m;
  for (size_t c = 0; c < score.size(); ++c) {
    if (c != best && score[c] - score[best] < options.min_gain) result.ambiguous = true;
  }
  return result;
}

ParamVector ShiftPlateByPitches(const ParamVector& values, const PlateGeometry& plate, int i,
                                int j) {
  ParamVector out = values;
  const Rigid3<double> base_from_plate = RigidFromPose(values.data() + kPlateOffset);
  const double d[3] = {i * plate.pitch, j * plate.pitch, 0.0};
  for (int r = 0; r < 3; ++r) {
    out[kPlateOffset + r] += base_from_plate.R[3 * r] * d[0] + base_from_plate.R[3 * r + 1] * d[1];
  }
  return out;
}

ParamVector TurnPlateQuarters(const ParamVector& values, int k) {
  ParamVector out = values;
  Rigid3<double> base_from_plate = RigidFromPose(values.data() + kPlateOffset);
  const int q = ((k % 4) + 4) % 4;
  const double c[4] = {1.0, 0.0, -1.0, 0.0}, s[4] = {0.0, 1.0, 0.0, -1.0};  // exact
  Rigid3<double> turn{};
  turn.R[0] = c[q];
  turn.R[1] = -s[q];
  turn.R[3] = s[q];
  turn.R[4] = c[q];
  turn.R[8] = 1.0;
  PoseFromRigid(Compose(base_from_plate, turn), out.data() + kPlateOffset);
  return out;
}

PlateTwin NearestPlateTwin(const Observations& obs, const ParamVector& values,
                           const ParamVector& start, const PlateGeometry& plate,
                           const PitchShiftOptions& options, int threads) {
  PitchShiftOptions in_place = options;
  in_place.max_shift = 0;
  const double s0 = SearchPitchShifts(obs, values, plate, in_place, threads).score_current;
  const Rigid3<double> start_rotation = RigidFromPose(start.data() + kPlateOffset);
  auto angle_from_start = [&](const ParamVector& v) {
    const Rigid3<double> r = RigidFromPose(v.data() + kPlateOffset);
    double trace = 0.0;  // trace(R_start^T R)
    for (int i = 0; i < 9; ++i) trace += start_rotation.R[i] * r.R[i];
    return std::acos(std::clamp(0.5 * (trace - 1.0), -1.0, 1.0)) / kDegToRad;
  };
  PlateTwin twin;
  twin.distance_deg = angle_from_start(values);
  twin.exact_twins = 1;
  for (int k = 1; k < 4; ++k) {
    const ParamVector turned = TurnPlateQuarters(values, k);
    const double sk = SearchPitchShifts(obs, turned, plate, in_place, threads).score_current;
    if (!(std::abs(sk - s0) <= 1e-9)) continue;
    ++twin.exact_twins;
    const double d = angle_from_start(turned);
    if (d < twin.distance_deg - 1.0) {  // nearer by 1 deg at least: a near tie keeps the fit
      twin.distance_deg = d;
      twin.quarter_turns = k;
    }
  }
  twin.turned_deg = 90.0 * twin.quarter_turns;
  return twin;
}

}  // namespace lpcal
