// The report's structure views (solver/report_data.h): the binning by hand, and on a
// noise-free simulation the per-scan means of a plate moved by a known height.
#include "solver/report_data.h"

#include <gtest/gtest.h>

#include <cmath>

#include "model/pose.h"
#include "small_simulation.h"

namespace lpcal {
namespace {

// x = 0 .. 319 (10 points per bin of 32), e = the bin's index k plus +-0.5 alternating, one
// point rejected: every bin's mean is k by hand (the rejected point not counted), its std
// that of +-0.5 over 10 points, sqrt(10 * 0.25 / 9).
TEST(ReportDataTest, BinsByHand) {
  std::vector<double> x, e;
  std::vector<bool> accepted;
  for (int i = 0; i < 320; ++i) {
    x.push_back(i);
    e.push_back(i / 10 + (i % 2 ? 0.5 : -0.5));
    accepted.push_back(true);
  }
  x.push_back(1000.0);  // beyond the range of the accepted points, rejected: no bin widens
  e.push_back(99.0);
  accepted.push_back(false);
  const BinnedDeviation b = BinDeviation(x, e, accepted);
  ASSERT_EQ(b.count.size(), static_cast<size_t>(kStructureBins));
  EXPECT_EQ(b.x0, 0.0);
  EXPECT_NEAR(b.width, 319.0 / kStructureBins, 1e-6);
  // Bins of width 319/32 = 9.97: bin k holds x in [9.97k, 9.97(k+1)), so the counts are 10
  // except where a multiple of 9.97 passes a whole x (the 32nd holds x = 319 too).
  size_t total = 0;
  for (int k = 0; k < kStructureBins; ++k) {
    total += b.count[k];
    EXPECT_NEAR(b.mean[k], k, 0.5) << k;  // within the +-0.5 of its points
  }
  EXPECT_EQ(total, 320u);
  EXPECT_NEAR(b.mean[0], 0.0, 1e-12);  // x = 0..9: five +0.5 and five -0.5
  EXPECT_NEAR(b.std[0], std::sqrt(10 * 0.25 / 9), 1e-12);
}

// Detection noise and the robot's error off: at the truth every deviation is the simulator's
// ray-traced plate against the exact one (~0); with the plate's pose 10 um higher along Z_B,
// every point's Z_R drops by 10 um R_BR(2,2) (P_R = R_BR^T (P_B - t)), so each scan's mean
// deviation rises by that, up to the in-plane shift's effect on the groove walls (10 um x
// |R_BR(2,0..1)| ~ 0.2 um along X_R, Y_R, times a wall's slope, averaged with the flats':
// measured within 0.08 % per scan; 1 % and, for bins that hold more walls, 2 %).
TEST(ReportDataTest, PerScanMeansOfAMovedPlate) {
  SimulationOptions so = SmallSimulation("detection-only", 8);
  so.sigma_v_px = 0.0;
  so.robot_translation_mm = so.robot_rotation_deg = so.robot_jitter_mm = 0.0;
  const SimulationOutput sim = Simulate(so);
  const PlateGeometry plate;
  const ReportData at_truth = BuildReportData(sim.scans, so.truth, plate, 1.0);
  ASSERT_EQ(at_truth.per_scan.size(), sim.scans.scans.size());
  for (const ScanDeviation& s : at_truth.per_scan) {
    ASSERT_GT(s.points, 100u);
    EXPECT_LT(std::abs(s.mean), 1e-9);  // mm: measured ~1e-13, the ray tracer's rounding
  }
  ParamVector moved = so.truth;
  const double delta = 0.01;
  moved[kZBR] += delta;
  const Rigid3<double> base_from_plate = RigidFromPose(so.truth.data() + kPlateOffset);
  const double expected = delta * base_from_plate.R[8];  // R(2,2), row-major
  const ReportData d = BuildReportData(sim.scans, moved, plate, 1.0);
  for (size_t s = 0; s < d.per_scan.size(); ++s) {
    std::printf("scan %zu: mean %.6f mm (expected %.6f), at the truth %.2e\n", s,
                d.per_scan[s].mean, expected, at_truth.per_scan[s].mean);
    EXPECT_NEAR(d.per_scan[s].mean, expected, 0.01 * expected) << "scan " << s;
    EXPECT_GT(d.per_scan[s].range_mm, 0.0);
  }
  // The structure views see the same shift everywhere: every bin with points near it.
  for (const BinnedDeviation* b : {&d.by_u, &d.by_v, &d.by_range}) {
    for (size_t k = 0; k < b->count.size(); ++k) {
      if (b->count[k] > 0) {
        EXPECT_NEAR(b->mean[k], expected, 0.02 * expected) << k;
      }
    }
  }
}

}  // namespace
}  // namespace lpcal
