#include "solver/plan_proposal.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "solver/covariance.h"
#include "solver/data_checks.h"
#include "solver/observations.h"

namespace lpcal {

namespace {

constexpr int P = kNumParams;

// A scan's share of a plan's information sums (solver/covariance.h), scaled to the plan's
// profiles (the header); a plan's sums are its scans' added.
// Under the arm model (robot_model "arm") the sandwich's middle is B + D D^T with D the sum
// over every scan of C_j A_kappa,j (solver/covariance.h): B and D add over scans, D D^T does
// not, so D is kept apart and squared for the plan (PlanStd).
struct Contribution {
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(P, P), Hs = Eigen::MatrixXd::Zero(P, P),
                  B = Eigen::MatrixXd::Zero(P, P), D = Eigen::MatrixXd::Zero(P, kArmCellErrors);
  double sum_s2 = 0.0, trace_robot = 0.0, points = 0.0;
  void Add(const Contribution& c, double sign) {
    H += sign * c.H;
    Hs += sign * c.Hs;
    B += sign * c.B;
    D += sign * c.D;
    sum_s2 += sign * c.sum_s2;
    trace_robot += sign * c.trace_robot;
    points += sign * c.points;
  }
};

struct CandidateSums {
  ScanPlanEntry entry;
  size_t points = 0;         // on the plate at candidate_profiles profiles
  bool unreachable = false;  // the arm model's kinematics does not reach its poses
  Contribution share;
};

SimulationOptions NominalScans(const CalibrationOptions& config, const ProposalOptions& o,
                               const std::vector<ScanPlanEntry>& plan, int profiles) {
  SimulationOptions so = NominalCellSimulation(config, o.width, o.height);
  so.plan = plan;
  so.profiles_per_scan = profiles;
  so.step_mm = o.scan_length_mm / (profiles - 1);
  return so;
}

// `rho`: the plan's profiles over the candidate's (the header's scaling; 1 by default).
CandidateSums EvaluateCandidate(const CalibrationOptions& config, const ProposalOptions& o,
                                const ScanPlanEntry& e, double rho) {
  CandidateSums c;
  c.entry = e;
  const int profiles = o.candidate_profiles > 0 ? o.candidate_profiles : o.profiles;
  const SimulationOutput sim = Simulate(NominalScans(config, o, {e}, profiles));
  ReductionOptions reduction = config.reduction;
  reduction.dN = 1;  // the candidate's profiles all count; the scaling takes dN
  const Observations obs = BuildObservations(sim.scans, config.clip, reduction);
  c.points = obs.NumPoints();
  if (c.points == 0) return c;
  const PlateSurface surface(config.lm.blend_schedule_mm.back());
  const InformationSums s =
      AccumulateInformation(obs, config.values, config.plate, surface, PointLoss::Squared(),
                            config.lm.final_stage_residual, config.uncertainty, 1);
  if (!s.arm_unreachable.empty()) {
    c.unreachable = true;
    return c;
  }
  CHECK_EQ(s.scans.size(), 1u);
  // B = C U C^T + u_j^2 Jit (+ the arm's joint noise + D D^T): the rigid part grows with
  // rho^2, the per-profile parts (jitter, joint noise) and D with rho (D D^T with rho^2).
  const double uj2 = config.uncertainty.u_jitter_mm * config.uncertainty.u_jitter_mm;
  const ScanInformation& scan = s.scans[0];
  Eigen::MatrixXd per_profile = uj2 * scan.Jit;
  Eigen::MatrixXd rigid = s.B - per_profile;
  if (scan.arm_D.size() > 0) {
    per_profile += scan.arm_noise;
    rigid -= scan.arm_noise + scan.arm_D * scan.arm_D.transpose();
    c.share.D = rho * scan.arm_D;
  }
  c.share.H = rho * s.H;
  c.share.Hs = rho * s.Hs;
  c.share.B = rho * rho * rigid + rho * per_profile;
  c.share.sum_s2 = rho * s.sum_s2;
  c.share.trace_robot = rho * s.trace_robot;
  c.share.points = rho * static_cast<double>(s.points);
  return c;
}

// The std of each parameter from a plan's sums (NaN: undetermined or not free).
ParamVector PlanStd(const Contribution& plan, const CalibrationOptions& config, double sigma_v) {
  InformationSums sums;
  sums.H = plan.H;
  sums.Hs = plan.Hs;
  sums.B = plan.B + plan.D * plan.D.transpose();
  sums.sum_s2 = plan.sum_s2;
  sums.trace_robot = plan.trace_robot;
  sums.points = static_cast<size_t>(plan.points);
  sums.noise.sigma_v = sigma_v;
  sums.noise.triplets = kMinNoiseTriplets;
  sums.sum_sq = sigma_v * sigma_v * sums.sum_s2 + sums.trace_robot;
  const CovarianceEstimate cov = CovarianceFromInformation(sums, config.optimize, config.weight,
                                                           config.uncertainty, config.stated_u);
  ParamVector out;
  for (int i = 0; i < P; ++i) out[i] = cov.Std(i);
  return out;
}

struct Score {
  double geometric_mean = std::numeric_limits<double>::infinity();
  double max_ratio = std::numeric_limits<double>::infinity();
  bool feasible = false;
};

Score ScoreOf(const ParamVector& std, const ParamVector& target, const std::vector<int>& criterion,
              double max_ratio) {
  Score s;
  double log_sum = 0.0, worst = 0.0;
  for (int i : criterion) {
    const double r = std[i] / target[i];
    if (!std::isfinite(r) || !(r > 0.0)) return s;
    log_sum += std::log(r);
    worst = std::max(worst, r);
  }
  s.geometric_mean = std::exp(log_sum / static_cast<double>(criterion.size()));
  s.max_ratio = worst;
  s.feasible = worst <= max_ratio;
  return s;
}

// a better than b: feasible first, then the smaller geometric mean (then the smaller worst).
bool Better(const Score& a, const Score& b) {
  if (a.feasible != b.feasible) return a.feasible;
  if (!a.feasible) return a.max_ratio < b.max_ratio;
  return a.geometric_mean < b.geometric_mean - 1e-12;
}

}  // namespace

std::string ProposalOptions::Check() const {
  std::string e;
  if (scans < 3 || scans > 200) e += "the number of scans must be within 3 .. 200; ";
  if (profiles < 2) e += "profiles must be at least 2; ";
  if (!(scan_length_mm > 0.0)) e += "the scan length must be positive; ";
  if (!(standoff_min_mm > 0.0 && standoff_max_mm >= standoff_min_mm && standoff_step_mm > 0.0))
    e += "the stand-off range must be positive and ordered; ";
  if (!(tilt_max_deg >= 0.0 && tilt_max_deg <= 45.0 && tilt_step_deg > 0.0))
    e += "the tilt limit must lie within 0 .. 45 deg with a positive step; ";
  if (!(max_ratio >= 1.0)) e += "max_ratio must be at least 1; ";
  if (candidate_profiles != 0 && candidate_profiles < 3)
    e += "candidate_profiles must be 0 (the plan's) or at least 3; ";
  if (!(sigma_v_px > 0.0)) e += "sigma_v must be positive; ";
  if (!e.empty()) e.resize(e.size() - 2);
  return e;
}

ProposedPlan ProposePlan(const CalibrationOptions& requested, const ProposalOptions& o) {
  ProposedPlan out;
  if (const std::string e = o.Check(); !e.empty()) {
    out.warnings.push_back("invalid proposal options: " + e);
    return out;
  }
  CalibrationOptions config = requested;
  if (config.hand_eye_start == StartSource::kAuto || config.plate_start == StartSource::kAuto) {
    out.warnings.push_back(
        "the configuration's hand-eye or plate is \"auto\": a plan needs their nominal values "
        "(the cell it proposes for)");
    return out;
  }
  if (const std::string e = config.Check(); !e.empty()) {
    out.warnings.push_back("invalid options: " + e);
    return out;
  }
  out.criterion = o.criterion;
  if (out.criterion.empty()) {
    for (int i : {static_cast<int>(kF), static_cast<int>(kL), static_cast<int>(kAlpha)})
      out.criterion.push_back(i);
    for (int i = kHandEyeOffset; i < kHandEyeOffset + kPoseSize; ++i) out.criterion.push_back(i);
  }
  out.criterion.erase(std::remove_if(out.criterion.begin(), out.criterion.end(),
                                     [&](int i) { return !config.optimize[i]; }),
                      out.criterion.end());
  if (out.criterion.empty()) {
    out.warnings.push_back("no parameter of the criterion is free");
    return out;
  }
  // The paper's plan, cut or repeated to N scans.
  const std::vector<ScanPlanEntry> paper = PaperScanPlan();
  for (int k = 0; k < o.scans; ++k) {
    ScanPlanEntry e = paper[k % paper.size()];
    if (k >= static_cast<int>(paper.size())) e.id += "_" + std::to_string(k / paper.size() + 1);
    out.paper_entries.push_back(e);
  }
  // Candidates: the grid, then the paper's own scans (in the grid when its steps allow).
  std::vector<ScanPlanEntry> grid;
  const int n_d = static_cast<int>(std::floor(
                      (o.standoff_max_mm - o.standoff_min_mm) / o.standoff_step_mm + 1e-9)) +
                  1;
  const int n_t = static_cast<int>(std::floor(o.tilt_max_deg / o.tilt_step_deg + 1e-9));
  for (int a = 0; a < n_d; ++a) {
    const double d = o.standoff_min_mm + a * o.standoff_step_mm;
    for (int i = -n_t; i <= n_t; ++i) {
      for (int j = -n_t; j <= n_t; ++j) {
        char id[48];
        std::snprintf(id, sizeof(id), "d%05.1f_rx%+03.0f_ry%+03.0f", d, i * o.tilt_step_deg,
                      j * o.tilt_step_deg);
        grid.push_back({id, d, i * o.tilt_step_deg, j * o.tilt_step_deg});
      }
    }
  }
  // The paper's scans (for the targets), each after the grid: a grid scan of the same
  // stand-off and tilts is then left out of the candidates (no twin).
  const size_t first_paper = grid.size();
  for (const ScanPlanEntry& e : paper) grid.push_back(e);
  std::vector<bool> twin(grid.size(), false);
  for (size_t k = 0; k < first_paper; ++k) {
    for (const ScanPlanEntry& e : paper) {
      if (grid[k].standoff_mm == e.standoff_mm && grid[k].rx_deg == e.rx_deg &&
          grid[k].ry_deg == e.ry_deg)
        twin[k] = true;
    }
  }
  const int candidate_profiles = o.candidate_profiles > 0 ? o.candidate_profiles : o.profiles;
  const double rho = std::ceil(static_cast<double>(o.profiles) / std::max(1, config.reduction.dN)) /
                     candidate_profiles;
  std::vector<CandidateSums> all(grid.size());
  ParallelFor(grid.size(), config.lm.threads, [&](size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) all[k] = EvaluateCandidate(config, o, grid[k], rho);
  });
  // The field of view: against the level scan at the same stand-off.
  std::map<double, size_t> level;  // stand-off: the level scan's points
  for (const CandidateSums& c : all) {
    if (c.entry.rx_deg == 0.0 && c.entry.ry_deg == 0.0) {
      level[c.entry.standoff_mm] = std::max(level[c.entry.standoff_mm], c.points);
    }
  }
  std::vector<const CandidateSums*> kept;
  for (size_t k = 0; k < all.size(); ++k) {
    const CandidateSums& c = all[k];
    if (c.unreachable) ++out.unreachable;
    if (!twin[k] && !c.unreachable && c.points > 0 &&
        static_cast<double>(c.points) >= o.min_points_share * level[c.entry.standoff_mm])
      kept.push_back(&c);
  }
  out.candidates = kept.size();
  // The paper plan's std: the targets.
  std::vector<const CandidateSums*> plan;
  Contribution total;
  for (int k = 0; k < o.scans; ++k) {
    plan.push_back(&all[first_paper + k % paper.size()]);
    if (plan.back()->unreachable) {
      out.warnings.push_back(
          "the arm model (uncertainty.arm) does not reach the paper plan's scan " +
          plan.back()->entry.id +
          " at this cell: no target to compare with (uncertainty.arm.dh, "
          "branch_deg)");
      return out;
    }
    total.Add(plan.back()->share, 1.0);
  }
  const ParamVector target = PlanStd(total, config, o.sigma_v_px);
  for (int i : out.criterion) {
    if (!std::isfinite(target[i])) {
      out.warnings.push_back(std::string("the paper's plan leaves ") + ParamName(i) +
                             " undetermined at this cell: no target to compare with");
      return out;
    }
  }
  // Fedorov exchange: scan k out of the running total, each candidate in its place.
  Score current = ScoreOf(target, target, out.criterion, o.max_ratio);
  for (out.sweeps = 0; out.sweeps < o.max_sweeps;) {
    ++out.sweeps;
    bool changed = false;
    for (int k = 0; k < o.scans; ++k) {
      Contribution without = total;
      without.Add(plan[k]->share, -1.0);
      const CandidateSums* best = plan[k];
      Score best_score = current;
      for (const CandidateSums* c : kept) {
        if (c == plan[k]) continue;
        Contribution with = without;
        with.Add(c->share, 1.0);
        const Score s =
            ScoreOf(PlanStd(with, config, o.sigma_v_px), target, out.criterion, o.max_ratio);
        if (Better(s, best_score)) {
          best = c;
          best_score = s;
        }
      }
      if (best != plan[k]) {
        total = without;
        total.Add(best->share, 1.0);
        plan[k] = best;
      }
      if (best_score.geometric_mean < current.geometric_mean - 1e-12) changed = true;
      current = best_score;
    }
    if (!changed) break;
  }
  out.searched_std = PlanStd(total, config, o.sigma_v_px);
  // Ids unique: a repeated scan gets _2, _3, ...
  for (size_t k = 0; k < plan.size(); ++k) {
    ScanPlanEntry e = plan[k]->entry;
    int repeats = 0;
    for (size_t j = 0; j < k; ++j) repeats += plan[j]->entry.id == e.id;
    if (repeats > 0) e.id += "_" + std::to_string(repeats + 1);
    out.entries.push_back(e);
  }
  // Both plans predicted exactly, as lpcal plan predicts them.
  const SimulationOptions proposed = NominalScans(config, o, out.entries, o.profiles);
  out.scans = Simulate(proposed);
  out.prediction = PredictPlan(out.scans.scans, config, o.sigma_v_px);
  const SimulationOutput paper_scans =
      Simulate(NominalScans(config, o, out.paper_entries, o.profiles));
  out.paper = PredictPlan(paper_scans.scans, config, o.sigma_v_px);
  if (!out.prediction.computed || !out.paper.computed) {
    out.warnings.push_back("the exact prediction of the proposed or the paper's plan failed");
    for (const std::string& w : out.prediction.warnings) out.warnings.push_back(w);
    return out;
  }
  ParamVector proposed_std, paper_std;
  for (int i = 0; i < P; ++i) {
    proposed_std[i] = out.prediction.covariance.Std(i);
    paper_std[i] = out.paper.covariance.Std(i);
  }
  const Score exact = ScoreOf(proposed_std, paper_std, out.criterion, o.max_ratio);
  out.geometric_mean_ratio = exact.geometric_mean;
  out.max_ratio = exact.max_ratio;
  out.computed = true;
  return out;
}

}  // namespace lpcal
