#include "model/plate.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace lpcal {
namespace {

const PlateGeometry kPlate;

TEST(PlateTest, GrooveLayout) {
  EXPECT_EQ(kPlate.MaxIndexX(), 6);  // x = 0, +-25 ... +-150
  EXPECT_EQ(kPlate.MaxIndexY(), 4);  // y = 0, +-25 ... +-100 (no phantom at +-125)
  EXPECT_NEAR(kPlate.GrooveHalfWidth(false), 8.0, 1e-12);
  EXPECT_NEAR(kPlate.GrooveHalfWidth(true), 10.965856099730654, 1e-12);
  EXPECT_TRUE(kPlate.Check().empty());
}

// Ref at hand-computed points (docs/model.md eqs. 13-14 as corrected).
TEST(PlateTest, ExactHeightAtKnownPoints) {
  EXPECT_DOUBLE_EQ(ExactPlateHeight(kPlate, 12.5, 12.5), 0.0);    // between grooves
  EXPECT_DOUBLE_EQ(ExactPlateHeight(kPlate, 0.0, 12.5), -6.5);    // central groove bottom
  EXPECT_DOUBLE_EQ(ExactPlateHeight(kPlate, 25.0, 12.5), -4.0);   // small groove bottom
  EXPECT_DOUBLE_EQ(ExactPlateHeight(kPlate, -25.0, 12.5), -4.0);  // both halves of a groove
  EXPECT_DOUBLE_EQ(ExactPlateHeight(kPlate, 12.5, 0.0), -6.5);    // central y-groove
  EXPECT_DOUBLE_EQ(ExactPlateHeight(kPlate, 0.0, 0.0), -6.5);     // crossing: deepest wins
  EXPECT_DOUBLE_EQ(ExactPlateHeight(kPlate, 25.0, 0.0), -6.5);
  // d = 6 from a small groove: 10 - 4 - sqrt(100 - 36) = -2.
  EXPECT_NEAR(ExactPlateHeight(kPlate, 31.0, 12.5), -2.0, 1e-14);
  EXPECT_NEAR(ExactPlateHeight(kPlate, 12.5, -106.0), -2.0, 1e-14);
  // The y-groove at 125 does not exist: flat there.
  EXPECT_DOUBLE_EQ(ExactPlateHeight(kPlate, 12.5, 118.0), 0.0);
  EXPECT_DOUBLE_EQ(ExactPlateHeight(kPlate, 12.5, 125.0), 0.0);
  // The x-groove at 150 exists.
  EXPECT_DOUBLE_EQ(ExactPlateHeight(kPlate, 150.0, 12.5), -4.0);
  // Edge: d = w exactly gives 0.
  EXPECT_NEAR(ExactPlateHeight(kPlate, 33.0, 12.5), 0.0, 1e-14);
}

// A bowed top (model/plate.h): b at the centre, b/2 at the edges' middles, 0 at the corners,
// added to the grooves (a groove bottom at (25, 12.5): -4 + b (1 - 2 (25^2/320^2 +
// 12.5^2/240^2)) = -4 + 0.982367621528 b); the same on the smooth and the blurred surfaces.
TEST(PlateTest, BowByHand) {
  PlateGeometry bowed = kPlate;
  bowed.bow_mm = 0.02;
  EXPECT_NEAR(ExactPlateHeight(bowed, 12.5, 12.5) - ExactPlateHeight(kPlate, 12.5, 12.5),
              0.02 * (1.0 - 2.0 * (12.5 * 12.5 / (320.0 * 320.0) + 12.5 * 12.5 / (240.0 * 240.0))),
              1e-15);
  EXPECT_NEAR(ExactPlateHeight(bowed, 25.0, 12.5), -4.0 + 0.02 * 0.982367621528, 1e-13);
  EXPECT_NEAR(BowHeight(bowed, 0.0, 0.0), 0.02, 1e-16);
  EXPECT_NEAR(BowHeight(bowed, 160.0, 0.0), 0.01, 1e-16);
  EXPECT_NEAR(BowHeight(bowed, 0.0, -120.0), 0.01, 1e-16);
  EXPECT_NEAR(BowHeight(bowed, 160.0, 120.0), 0.0, 1e-16);
  for (double blend : {0.3, 0.005}) {
    EXPECT_NEAR(PlateHeight(bowed, 12.5, 40.0, blend) - PlateHeight(kPlate, 12.5, 40.0, blend),
                BowHeight(bowed, 12.5, 40.0), 1e-15);
  }
  EXPECT_NEAR(
      BlurredPlateHeight(bowed, 30.0, 40.0, 12.5) - BlurredPlateHeight(kPlate, 30.0, 40.0, 12.5),
      BowHeight(bowed, 30.0, 40.0), 1e-15);
}

// The smooth plate lies within [Ref - b/2, Ref] and equals Ref far from any edge; the
// largest deviation found on a dense sweep is printed per width (docs/model.md).
TEST(PlateTest, SmoothDeviationBoundAtEachWidth) {
  for (double b : {1.5, 1.0, 0.3, 0.1, 0.03, 0.01, 0.003}) {
    double worst = 0.0, worst_single = 0.0;
    for (double x = -165.0; x <= 165.0; x += 0.0137) {
      for (double y : {12.5, 0.0, 3.1, 8.0, 25.0, 33.0, 96.0}) {
        const double exact = ExactPlateHeight(kPlate, x, y);
        const double smooth = PlateHeight(kPlate, x, y, b);
        ASSERT_LE(smooth, exact + 1e-12) << x << " " << y;
        worst = std::max(worst, exact - smooth);
        if (y == 12.5) worst_single = std::max(worst_single, exact - smooth);
      }
    }
    EXPECT_LE(worst, 0.5 * b + 1e-12);
    EXPECT_LE(worst_single, 0.25 * b + 1e-12);
    EXPECT_GT(worst_single, 0.2 * b);  // the bound is reached near the edges
    std::printf("blend %.3f mm: largest deviation %.4f mm (single groove %.4f mm)\n", b, worst,
                worst_single);
  }
  // Far from every edge the smooth plate is exact.
  EXPECT_DOUBLE_EQ(PlateHeight(kPlate, 12.5, 12.5, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(PlateHeight(kPlate, 25.0, 12.5, 1.0), -4.0);
}

// C1: the gradient is continuous. Central differences of the smooth plate agree with its
// autodiff gradient, and the gradient changes little over a tiny step across blend zones.
TEST(PlateTest, SmoothIsC1) {
  using J = ceres::Jet<double, 2>;
  const double b = 0.3;
  double worst_jump = 0.0;
  for (double x = 20.0; x <= 45.0; x += 0.001) {
    const double y = 0.5 * x - 3.0;  // crosses x- and y-grooves and their crossings
    const J a = PlateHeight(kPlate, J(x, 0), J(y, 1), b);
    const J c = PlateHeight(kPlate, J(x + 1e-7, 0), J(y + 0.5e-7, 1), b);
    worst_jump = std::max(worst_jump, std::abs(a.v[0] - c.v[0]) + std::abs(a.v[1] - c.v[1]));
    const double h = 1e-6;
    const double dx =
        (PlateHeight(kPlate, x + h, y, b) - PlateHeight(kPlate, x - h, y, b)) / (2 * h);
    EXPECT_NEAR(a.v[0], dx, 1e-4) << x;
  }
  // Curvature is at most ~1/b times the slope change (~2): a 1e-7 step moves the gradient by
  // well under 1e-4 unless it jumps.
  EXPECT_LT(worst_jump, 1e-4);
}

// The coarse surface is the box average of the exact groove profile (closed form against a
// fine midpoint sum), C1, and at half the pitch flat wherever only the evenly spaced small
// grooves are in reach: no neighbouring groove to lock onto.
TEST(PlateTest, BlurredProfileIsTheBoxAverage) {
  for (double s : {12.5, 4.0, 1.0}) {
    for (double x = -40.0; x <= 90.0; x += 0.7) {
      double sum = 0.0;
      const int n = 20000;
      for (int i = 0; i < n; ++i) {
        const double t = x - s + (i + 0.5) * (2.0 * s / n);
        sum += ExactPlateHeight(kPlate, t, 12.5);  // y = 12.5: between y-grooves
      }
      // Midpoint rule with 2e4 nodes on a profile with slope <= 1.83: error < 1e-6.
      EXPECT_NEAR(BlurredGrooveProfile(kPlate, x, kPlate.MaxIndexX(), s), sum / n, 1e-6)
          << s << " " << x;
    }
  }
  const double flat = BlurredGrooveProfile(kPlate, 60.0, kPlate.MaxIndexX(), 12.5);
  for (double x = 40.0; x <= 110.0; x += 1.3) {
    EXPECT_NEAR(BlurredGrooveProfile(kPlate, x, kPlate.MaxIndexX(), 12.5), flat, 1e-12) << x;
  }
  EXPECT_LT(BlurredGrooveProfile(kPlate, 0.0, kPlate.MaxIndexX(), 12.5),
            flat - 0.5);  // central trough
  using J = ceres::Jet<double, 1>;
  for (double x = -30.0; x <= 30.0; x += 0.01) {
    const J a = BlurredGrooveProfile(kPlate, J(x, 0), kPlate.MaxIndexX(), 4.0);
    const J b = BlurredGrooveProfile(kPlate, J(x + 1e-6, 0), kPlate.MaxIndexX(), 4.0);
    // P'' is at most ~(slope 1.83)/(2s) ~ 0.23/mm, so over a 1e-6 mm step the forward
    // difference is within ~1e-7 of P' and P' moves by ~1e-7: 1e-5 leaves room for rounding
    // (~1e-10 / 1e-6) and still fails on any jump of the derivative.
    EXPECT_NEAR(a.v[0], (b.a - a.a) / 1e-6, 1e-5) << x;
    EXPECT_LT(std::abs(a.v[0] - b.v[0]), 1e-5) << x;
  }
}

}  // namespace
}  // namespace lpcal
