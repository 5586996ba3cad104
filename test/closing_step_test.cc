#include "solver/closing_step.h"

#include <gtest/gtest.h>

#include <cmath>

namespace lpcal {
namespace {

// Two blocks over two columns (X_BR, Y_BR), each a single row [J | r] of 5 points' worth
// (points only enter s^2):
//   block 1: [2 0 | 1],  block 2: [0 1 | 2]
// so H = diag(4, 1), g = J^T r = (2, 2), |r|^2 = 5. By hand: delta = -H^-1 g = (-0.5, -2),
// g^T H^-1 g = 4/4 + 4/1 = 5, s^2 = 5 / (10 - 2) = 0.625, lambda = sqrt(5 / 0.625) = sqrt(8).
GramSlots HandSlots(const ParamVector& at) {
  GramSlots slots;
  slots.columns = {kXBR, kYBR};
  const double rows[2][3] = {{2, 0, 1}, {0, 1, 2}};
  for (const auto& row : rows) {
    BlockGram b;
    b.set = true;
    b.points = 5;
    for (int k = 0; k < kNumParams; ++k) b.at[k] = at[k];
    b.gram.resize(PackedSize(3));
    for (int i = 0; i < 3; ++i) {
      for (int j = i; j < 3; ++j) b.gram[PackedIndex(i, j, 3)] = row[i] * row[j];
    }
    slots.blocks.push_back(b);
  }
  return slots;
}

TEST(ClosingStepTest, PackedTriangle) {
  // 3 x 3 by rows: (0,0) (0,1) (0,2) (1,1) (1,2) (2,2).
  EXPECT_EQ(PackedSize(3), 6u);
  EXPECT_EQ(PackedIndex(0, 2, 3), 2u);
  EXPECT_EQ(PackedIndex(1, 1, 3), 3u);
  EXPECT_EQ(PackedIndex(1, 2, 3), 4u);
  EXPECT_EQ(PackedIndex(2, 2, 3), 5u);
  const Eigen::MatrixXd G = UnpackGram({1, 2, 3, 4, 5, 6}, 3);
  EXPECT_EQ(G(2, 1), 5.0);
  EXPECT_EQ(G(1, 2), 5.0);
  EXPECT_EQ(G(2, 0), 3.0);
}

TEST(ClosingStepTest, DecrementByHand) {
  ParamVector at{};
  at[kXBR] = 100.0;
  const NewtonDecrement d = DecrementFromSlots(HandSlots(at), at);
  ASSERT_TRUE(d.valid);
  EXPECT_NEAR(d.step[0], -0.5, 1e-15);
  EXPECT_NEAR(d.step[1], -2.0, 1e-15);
  EXPECT_NEAR(d.s2, 0.625, 1e-15);
  EXPECT_NEAR(d.lambda, std::sqrt(8.0), 1e-14);
}

TEST(ClosingStepTest, SlotsElsewhereOrUnsetOrSingularAreNoDecrement) {
  ParamVector at{};
  GramSlots slots = HandSlots(at);
  ParamVector moved = at;
  moved[kRZSZ] = 1e-12;  // one block written at other parameters: no decrement
  EXPECT_FALSE(DecrementFromSlots(slots, moved).valid);
  GramSlots unset = slots;
  unset.blocks[1].set = false;
  EXPECT_FALSE(DecrementFromSlots(unset, at).valid);
  GramSlots singular = slots;  // block 2's row zero in its J: H = diag(4, 0)
  for (double& v : singular.blocks[1].gram) v = 0.0;
  EXPECT_FALSE(DecrementFromSlots(singular, at).valid);
  EXPECT_FALSE(DecrementFromSlots(GramSlots(), at).valid);
}

// The rule (solver/closing_step.h): stop when the error expected after the step,
// (lambda / lambda_prev) lambda, is within tol / 2, or lambda itself within tol.
TEST(ClosingStepTest, StopRule) {
  double predicted = 0.0;
  // 0.4 after 10: rate 0.04, expected 0.016 <= 0.05.
  EXPECT_TRUE(TakeClosingStep(0.4, 10.0, 0.1, &predicted));
  EXPECT_NEAR(predicted, 0.016, 1e-15);
  // 1 after 10: expected 0.1 > 0.05.
  EXPECT_FALSE(TakeClosingStep(1.0, 10.0, 0.1, &predicted));
  EXPECT_NEAR(predicted, 0.1, 1e-15);
  // No rate yet: only a step already within tol.
  EXPECT_FALSE(TakeClosingStep(0.4, 0.0, 0.1, &predicted));
  EXPECT_TRUE(TakeClosingStep(0.08, 0.0, 0.1, &predicted));
  EXPECT_NEAR(predicted, 0.08, 1e-15);
  // A step that grew: the rate is capped at 1, the step itself counts.
  EXPECT_FALSE(TakeClosingStep(0.2, 0.1, 0.1, &predicted));
  EXPECT_NEAR(predicted, 0.2, 1e-15);
  EXPECT_TRUE(TakeClosingStep(0.09, 0.05, 0.1, &predicted));
  // Off.
  EXPECT_FALSE(TakeClosingStep(1e-9, 1.0, 0.0, &predicted));
}

}  // namespace
}  // namespace lpcal
