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
#ifndef LPCAL_SOLVER_PITCH_SHIFT_H_
#define LPCAL_SOLVER_PITCH_SHIFT_H_

#include <string>

#include "model/parameters.h"
#include "model/plate.h"
#include "solver/observations.h"

namespace lpcal {

struct PitchShiftOptions {
  int max_shift = 4;          // pitches along each axis (the paper's plate: 6 x 4 grooves a side)
  double cap_mm = 1.0;        // c: the paper's absolute gate (eq. 17, max_dz)
  size_t max_points = 60000;  // the subset's size (every n-th profile)
  double min_gain = 0.01;     // 1 % of the points: far above the noise of S (see the test)
};

struct PitchShiftResult {
  bool searched = false;       // false: the plate's X, Y or Z is held (a shift would move it)
  int shift_x = 0;             // i of the best shift (0, 0: stay)
  int shift_y = 0;             // j
  size_t points = 0;           // N
  double score_current = 0.0;  // S(0, 0) / (N c^2): the share-equivalent beyond the cap
  double score_best = 0.0;     // S(i, j) / (N c^2)
  bool ambiguous = false;      // another shift is within min_gain of the best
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

}  // namespace lpcal

#endif  // LPCAL_SOLVER_PITCH_SHIFT_H_
