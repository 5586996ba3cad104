// A proposed scan plan (`lpcal plan --propose N`): N scans of the simulator's scan motion
// (model/simulator.h: the line across the plate, the scan along X_R over the plate's
// length) at stand-offs and tilts within stated limits, chosen to minimize a stated
// criterion of the predicted std (solver/plan.h), starting from the paper's plan.
//
// Criterion. Over the criterion's parameters (default f, L, alpha and the six hand-eye
// parameters, those of them free), r_i = std_i / target_i with target_i the paper plan's
// predicted std for the same cell and settings: minimize the geometric mean of r_i subject to
// max r_i <= max_ratio (no parameter worse than that against the paper's plan); a parameter
// the plan leaves undetermined makes a plan infeasible.
//
// Candidates. Every stand-off of the grid (standoff_min .. standoff_max in standoff_step)
// x every tilt pair (rx, ry) with |rx|, |ry| <= tilt_max in tilt_step; a candidate whose
// line puts fewer than min_points_share of the level scan's points (at its stand-off) on the
// plate is left out (the plate in the field of view and the line across it). Each candidate
// is ray-traced once at the nominal cell (noise-free, at the plan's profiles unless
// candidate_profiles says fewer) and its information sums kept (solver/covariance.h); a
// plan's sums are the sum of its scans' (exact: the sums add over scans). With fewer
// candidate profiles they are scaled: H, H_s, sum s^2, N, tr(U J_eta^T J_eta) and the
// jitter's part of B grow with the profiles (rho = profiles / candidate_profiles), the
// per-scan robot part C U C^T with rho^2 (C = J^T J_eta sums over the scan's points); but
// the profiles then sample the grooves elsewhere: measured at 9 candidate profiles for 53,
// the exact prediction of the chosen plan came out 1.52 x the paper plan's in RZ_SZ against
// the limit 1.2 (1.196 at 53, exact).
//
// The arm model (uncertainty.robot_model "arm", solver/covariance.h). Its cell error is shared
// by every scan: the middle term D D^T, D = sum over the plan's scans of each scan's D_k. A
// candidate keeps its D_k apart from the sums that add (scaled by rho, as the per-profile
// parts: a scan's D sums its profiles'), and a plan's middle term is then its scans' B_k
// added plus (sum D_k)(sum D_k)^T: exact, as for one accumulation over all the plan's scans
// (plan_proposal_test). A candidate the arm's kinematics cannot reach from its branch is left
// out (counted in `unreachable`).
//
// Search. From the paper's plan (its first N scans, repeated beyond 15), Fedorov exchange:
// each scan in turn replaced by the candidate that lowers the criterion most (a scan may be
// repeated), until a sweep changes nothing or `max_sweeps`. Deterministic (no random choice).
// The chosen plan is then predicted exactly (PredictPlan at `profiles` a scan), as is the
// paper's, so both figures printed are those `lpcal plan` gives for the two plans.
#ifndef LPCAL_SOLVER_PLAN_PROPOSAL_H_
#define LPCAL_SOLVER_PLAN_PROPOSAL_H_

#include <string>
#include <vector>

#include "model/simulator.h"
#include "solver/calibration_options.h"
#include "solver/plan.h"

namespace lpcal {

struct ProposalOptions {
  int scans = 15;
  int profiles = 53;              // a scan's profiles in the proposed plan
  double scan_length_mm = 119.0;  // the paper's
  double standoff_min_mm = 75.0, standoff_max_mm = 125.0, standoff_step_mm = 12.5;
  double tilt_max_deg = 20.0, tilt_step_deg = 5.0;
  double min_points_share = 0.8;
  double max_ratio = 1.1;      // no criterion parameter's std above this x the paper plan's
  std::vector<int> criterion;  // empty: f, L, alpha, X_SZ .. RZ_SZ
  int candidate_profiles = 0;  // 0: `profiles` (exact; fewer are scaled, see the header)
  int max_sweeps = 8;
  double sigma_v_px = 0.1;
  int width = 659, height = 494;
  std::string Check() const;  // empty when valid, else the problems
};

struct ProposedPlan {
  bool computed = false;
  std::vector<ScanPlanEntry> entries, paper_entries;
  SimulationOutput scans;             // the proposed scans ray-traced at the nominal cell
  PlanPrediction prediction;          // of the proposed plan
  PlanPrediction paper;               // of the paper's plan (its first N scans, ...)
  ParamVector searched_std{};         // of the proposed plan from its scans' sums (the search's)
  std::vector<int> criterion;         // the parameters judged
  double geometric_mean_ratio = 0.0;  // of std / the paper's, over the criterion
  double max_ratio = 0.0;
  size_t candidates = 0;   // kept after the field-of-view check
  size_t unreachable = 0;  // candidates the arm model cannot reach (robot_model "arm")
  int sweeps = 0;
  std::vector<std::string> warnings;
};

// `config`: the nominal cell (values, not "auto"), the free parameters and the stated robot
// accuracy, as for PredictPlan.
ProposedPlan ProposePlan(const CalibrationOptions& config, const ProposalOptions& options);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_PLAN_PROPOSAL_H_
