// The plate's period: a fit that settled with the plate whole groove pitches over.
//
// The grooves repeat every pitch D along X_R and Y_R; only the deeper, wider central pair and
// the plate's edges break the period (model/plate.h). Moving base_from_plate by whole pitches
//   base_from_plate' = base_from_plate * Trans(i D, j D, 0)      (i, j integers)
// moves every measured point by (-i D, -j D, 0) in {R}, which leaves each point over a
// regular groove over a regular groove: the residuals change only where a scan sees a central
// groove or an edge. A local solver started a few pitches away cannot feel that difference
// (the coarse stage's trough is as wide as one pitch), so it can converge there: DEV a little
// above the right one, with the points that meet a central groove or an edge gated out.
//
// The search scores every shift (i, j), |i|, |j| <= max_shift, on the exact plate with the
// truncated square
//   S(i, j) = sum_k min(e_k^2, c^2),   a point off the plate's footprint counts c^2,
// over a subset of the profiles (every n-th, at most max_points points), and takes the best
// when it beats the current place by at least min_gain * N * c^2 (a share min_gain of the N
// points moved from beyond the cap to a fit): a tie (scans that see neither a central groove
// nor an edge) keeps the current place and is reported as ambiguous. The score needs only the
// plate-frame points, computed once: S costs N plate heights per shift.
//
// In two passes when N / kCoarseEvery >= min_coarse_points: every shift over every
// kCoarseEvery-th point first, then over all N only the current place and the shifts whose
// coarse score lies within max(kCoarseMargin, 5 min_gain) of the coarse best (typically the
// place and its neighbours when the plate sits right: 81 shifts cost ~10 + k passes of N/8
// instead of 81). The coarse score estimates a share of points, so its error is at most
// sqrt(0.25 / 4000) = 0.008 at the smallest coarse subset; the margin 0.05 is 6 of those,
// and a shift left out cannot be the best nor within min_gain (0.01) of it: the decision and
// every reported score are those of the one-pass search.
#ifndef LPCAL_SOLVER_PITCH_SHIFT_H_
#define LPCAL_SOLVER_PITCH_SHIFT_H_

#include <string>

#include "model/parameters.h"
#include "model/plate.h"
#include "solver/observations.h"

namespace lpcal {

constexpr size_t kCoarseEvery = 8;
constexpr double kCoarseMargin = 0.05;

struct PitchShiftOptions {
  int max_shift = 4;          // pitches along each axis (the paper's plate: 6 x 4 grooves a side)
  double cap_mm = 1.0;        // c: the paper's absolute gate (eq. 17, max_dz)
  size_t max_points = 60000;  // the subset's size (every n-th profile)
  double min_gain = 0.01;     // 1 % of the points: far above the noise of S (see the test)
  // A move also needs S(best) <= max_ratio * S(0, 0): a plate the period misplaced improves
  // 100-fold (0.27 -> 0.0025, the test); a fit wrong everywhere only by chance (0.42 -> 0.39
  // on a mislabelled-pose fit), where reruns would cost time and change nothing.
  double max_ratio = 0.5;
  // The two passes (above) from this many coarse points on (N / kCoarseEvery); fewer: one.
  size_t min_coarse_points = 4000;
};

struct PitchShiftResult {
  bool searched = false;       // false: the plate's X, Y or Z is held (a shift would move it)
  int shift_x = 0;             // i of the best shift (0, 0: stay)
  int shift_y = 0;             // j
  size_t points = 0;           // N
  double score_current = 0.0;  // S(0, 0) / (N c^2): the share-equivalent beyond the cap
  double score_best = 0.0;     // S(i, j) / (N c^2)
  bool ambiguous = false;      // another shift is within min_gain of the best
  size_t shifts_scored = 0;    // over all N points (the two passes, the header)
  bool Moves() const { return shift_x != 0 || shift_y != 0; }
  std::string Describe() const;  // for the result's record and the warnings
};

// True if base_from_plate's X, Y and Z are all free (the search may move them).
bool PitchShiftApplies(const ParamFlags& free);

PitchShiftResult SearchPitchShifts(const Observations& obs, const ParamVector& values,
                                   const PlateGeometry& plate, const PitchShiftOptions& options,
                                   int threads);

// values with base_from_plate moved by (i D, j D, 0) in {R}.
ParamVector ShiftPlateByPitches(const ParamVector& values, const PlateGeometry& plate, int i,
                                int j);

// The plate's twins. The plate is symmetric under a half turn about Z_R, and under a quarter
// turn too where no point lies near an edge (the groove pattern is the same along X_R and
// Y_R, the central grooves alike): base_from_plate * Rz(k 90 deg) fits such data exactly as
// well, with every other parameter the same. Of the turns k = 0..3 whose score S equals the
// fit's (|S_k - S_0| <= 1e-9: a point inside both footprints gives the same residual to
// rounding, 1e-15, a point that changes counts at least 1/N ~ 2e-5 at 60,000 points), the one
// whose rotation is nearest the start's plate rotation is kept (k = 0 on ties).
struct PlateTwin {
  int quarter_turns = 0;      // k of the twin kept
  double turned_deg = 0.0;    // k * 90
  int exact_twins = 1;        // how many of the four turns fit exactly as well (k = 0 counts)
  double distance_deg = 0.0;  // the kept twin's rotation angle from the start's plate rotation
};
PlateTwin NearestPlateTwin(const Observations& obs, const ParamVector& values,
                           const ParamVector& start, const PlateGeometry& plate,
                           const PitchShiftOptions& options, int threads);
// values with base_from_plate turned k quarter turns about Z_R (its translation kept).
ParamVector TurnPlateQuarters(const ParamVector& values, int k);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_PITCH_SHIFT_H_
