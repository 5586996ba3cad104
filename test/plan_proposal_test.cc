// A proposed scan plan (solver/plan_proposal.h): within its limits, no worse than the
// paper's plan it starts from, deterministic, and its prediction confirmed by the std a
// calibration of noisy scans of that plan reports.
#include "solver/plan_proposal.h"

#include <gtest/gtest.h>

#include <cmath>

#include "small_simulation.h"
#include "solver/calibrate.h"

namespace lpcal {
namespace {

// The paper's cell (the truth as the nominal cell), its robot's stated accuracy, a small
// search: 6 scans of 9 profiles, stand-offs 75/100/125 mm, tilts 0 and +-10 deg.
struct SmallProposal {
  CalibrationOptions config;
  ProposalOptions options;
  SmallProposal() {
    const SimulationOptions so = PresetOptions("paper");
    config.values = so.truth;
    config.lm.dev_every_iteration = false;
    options.scans = 6;
    options.profiles = 9;
    options.standoff_step_mm = 25.0;
    options.tilt_max_deg = 10.0;
    options.tilt_step_deg = 10.0;
  }
};

TEST(PlanProposalTest, WithinItsLimitsAndNoWorseThanThePaperPlan) {
  const SmallProposal s;
  const ProposedPlan p = ProposePlan(s.config, s.options);
  ASSERT_TRUE(p.computed);
  ASSERT_EQ(p.entries.size(), 6u);
  // 3 stand-offs x 9 tilt pairs, every one in view, and the paper's ry +-5 at each stand-off
  // (its level and rx +-10 scans are on the grid).
  EXPECT_EQ(p.candidates, 27u + 6u);
  for (const ScanPlanEntry& e : p.entries) {
    EXPECT_GE(e.standoff_mm, 75.0);
    EXPECT_LE(e.standoff_mm, 125.0);
    EXPECT_LE(std::abs(e.rx_deg), 10.0);
    EXPECT_LE(std::abs(e.ry_deg), 10.0);
  }
  std::printf("geometric mean %.3f, largest %.3f of the paper plan's\n", p.geometric_mean_ratio,
              p.max_ratio);
  // The exchange starts from the paper's plan and takes only improvements, judged on the
  // candidates' exact sums; the exact predictions of both plans (PredictPlan, the QR path)
  // could come out the other way only by rounding: 1e-9.
  EXPECT_LE(p.geometric_mean_ratio, 1.0 + 1e-9);
  EXPECT_LE(p.max_ratio, s.options.max_ratio + 1e-9);
  // Six scans leave room: the paper's first six are one stand-off's five orientations and
  // one level scan.
  EXPECT_LT(p.geometric_mean_ratio, 0.9);
  // Deterministic.
  const ProposedPlan q = ProposePlan(s.config, s.options);
  ASSERT_EQ(q.entries.size(), p.entries.size());
  for (size_t k = 0; k < p.entries.size(); ++k) EXPECT_EQ(q.entries[k].id, p.entries[k].id);
}

// Noisy scans of the proposed plan (the paper's robot and noise), calibrated from Table A1:
// the std it reports against the proposal's prediction, as plan_test does for the paper's
// plan (8 %: the measured sigma_v, the fitted values and Huber's pulled points).
TEST(PlanProposalTest, APredictionACalibrationConfirms) {
  const SmallProposal s;
  const ProposedPlan p = ProposePlan(s.config, s.options);
  ASSERT_TRUE(p.computed);
  SimulationOptions so = PresetOptions("paper");
  for (const auto& poses : p.scans.true_poses) so.poses.push_back(poses);
  for (const Scan& scan : p.scans.scans.scans) so.scan_ids.push_back(scan.id);
  so.seed = 3;
  const SimulationOutput sim = Simulate(so);
  CalibrationOptions o;
  HoldFixedAtTruth(so.truth, &o);
  o.lm.dev_every_iteration = false;
  const CalibrationResult r = Calibrate(sim.scans, o);
  ASSERT_TRUE(r.converged);
  for (int i : p.criterion) {
    const double predicted = p.prediction.covariance.Std(i), reported = r.covariance.Std(i);
    std::printf("%-6s predicted %.4g reported %.4g (%.3f)\n", ParamName(i), predicted, reported,
                predicted / reported);
    EXPECT_NEAR(predicted, reported, 0.08 * reported) << ParamName(i);
  }
}

// The arm model (robot_model "arm"): its cell error is shared by every scan, so the search
// squares the sum of its scans' D_k (solver/plan_proposal.h). The std the search judged the
// chosen plan by must then be the exact prediction's, from one accumulation over all its
// scans together (the QR path against the summed sums: measured 1.0e-10 of the std at most,
// asserted 1e-6); a search that squared each scan's D_k apart would miss the cross terms
// between scans.
TEST(PlanProposalTest, TheArmsSharedErrorSumsAsOneAccumulation) {
  SmallProposal s;
  s.config.uncertainty.robot_model = RobotErrorModel::kArm;
  const ProposedPlan p = ProposePlan(s.config, s.options);
  ASSERT_TRUE(p.computed) << (p.warnings.empty() ? "" : p.warnings[0]);
  int compared = 0;
  for (int i = 0; i < kNumParams; ++i) {
    const double exact = p.prediction.covariance.Std(i);
    if (!std::isfinite(exact)) continue;
    EXPECT_NEAR(p.searched_std[i], exact, 1e-6 * exact) << ParamName(i);
    ++compared;
  }
  EXPECT_GE(compared, 12);
  // The shared error matters here: the same plan without it (the rigid per-scan model with
  // no stated u) predicts a std of RZ_BR several times smaller.
  CalibrationOptions rigid = s.config;
  rigid.uncertainty.robot_model = RobotErrorModel::kRigidPerScan;
  rigid.uncertainty.u_robot_mm = rigid.uncertainty.u_robot_deg = 0.0;
  rigid.uncertainty.u_jitter_mm = 0.0;
  const PlanPrediction without = PredictPlan(p.scans.scans, rigid, s.options.sigma_v_px);
  ASSERT_TRUE(without.computed);
  std::printf("RZ_BR: arm %.4g deg, detection alone %.4g deg\n", p.prediction.covariance.Std(kRZBR),
              without.covariance.Std(kRZBR));
  EXPECT_GT(p.prediction.covariance.Std(kRZBR), 2.0 * without.covariance.Std(kRZBR));
}

TEST(PlanProposalTest, RefusesBadLimitsAndAutoStarts) {
  SmallProposal s;
  s.options.tilt_max_deg = 60.0;
  EXPECT_NE(s.options.Check().find("tilt limit"), std::string::npos);
  EXPECT_FALSE(ProposePlan(s.config, s.options).computed);
  SmallProposal t;
  t.config.plate_start = StartSource::kAuto;
  const ProposedPlan p = ProposePlan(t.config, t.options);
  EXPECT_FALSE(p.computed);
  ASSERT_FALSE(p.warnings.empty());
  EXPECT_NE(p.warnings[0].find("nominal values"), std::string::npos);
}

}  // namespace
}  // namespace lpcal
