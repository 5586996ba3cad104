#include "solver/auto_start.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <numeric>
#include <sstream>
#include <vector>

#include "ceres/ceres.h"
#include "model/pose.h"
#include "model/profilometer.h"
#include "model/transform_chain.h"

namespace lpcal {

namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

constexpr size_t kMaxProfiles = 300;      // the subset: every n-th profile ...
constexpr size_t kPointsPerProfile = 20;  // ... and at most this many points of each
constexpr size_t kGridPoints = 1500;      // the grid's scores use every m-th of the subset
// A point's range against the median of its kNeighbours neighbours on either side along the
// line: the steepest groove wall (slope 1.83, model/plate.h) rises 1.1 mm over three points
// 0.2 mm apart (the paper's full column density), the median of the six less; a random row
// is tens of mm off.
constexpr int kNeighbours = 3;
constexpr double kOutlierStepMm = 2.0;
constexpr int kGridDirections = 100;           // Z_S directions: sqrt(4 pi / 100) = 20 deg apart
constexpr int kGridRolls = 18;                 // rolls about Z_S, 20 deg apart
constexpr int kGridIterations = 8;             // Gauss-Newton steps per grid rotation (Q held)
constexpr int kRefined = 6;                    // the best grid rotations refined with Q free ...
constexpr double kRefineSeparationDeg = 30.0;  // ... that lie this far apart
constexpr int kRefineIterations = 40;
constexpr double kDistinctDeg = 20.0;    // a refined rotation this far from the best is another
constexpr double kTwinTolerance = 1e-9;  // as solver/pitch_shift.h's twins
// The laser sheet at least 30 deg from the plate's plane: triangulation needs it steep.
constexpr double kMaxSheetCos = 0.866;
constexpr double kDegenerate = 1e30;  // the score of a rotation ruled out

// The subset: P_S of each point (nominal intrinsics) and its profile's base_from_flange, in
// base coordinates centred at the mean flange position (so that the plane's tilt and offset
// are not coupled through a lever of a metre).
struct Sample {
  std::vector<Vec3> p;          // P_S
  std::vector<int> pose;        // index into R, t
  std::vector<size_t> index;    // the point's index in the observations
  std::vector<size_t> profile;  // its profile's
  std::vector<Mat3> R;          // base_from_flange rotation
  std::vector<Vec3> t;          // base_from_flange translation - centre
  Vec3 centre = Vec3::Zero();
  size_t size() const { return p.size(); }
};

Sample TakeSample(const Observations& obs, const ParamVector& values) {
  Sample s;
  const size_t profile_stride =
      std::max<size_t>(1, (obs.profiles.size() + kMaxProfiles - 1) / kMaxProfiles);
  const double* intrinsics = values.data() + kIntrinsicOffset;
  const SensorTrig<double> trig = SensorTrigOf(intrinsics);
  for (const ProfileObservation& po : obs.profiles) s.centre += Vec3(po.base_from_flange.t);
  if (!obs.profiles.empty()) s.centre /= static_cast<double>(obs.profiles.size());
  for (size_t k = 0; k < obs.profiles.size(); k += profile_stride) {
    const ProfileObservation& po = obs.profiles[k];
    const size_t n = po.end - po.begin;
    if (n == 0) continue;
    const int pose = static_cast<int>(s.R.size());
    s.R.push_back(Eigen::Map<const RowMat3>(po.base_from_flange.R));
    s.t.push_back(Vec3(po.base_from_flange.t) - s.centre);
    const size_t stride = std::max<size_t>(1, (n + kPointsPerProfile - 1) / kPointsPerProfile);
    for (size_t i = po.begin; i < po.end; i += stride) {
      double p[3];
      SensorPointOf(obs.sensor_xz, intrinsics, trig, obs.A(i), obs.v[i], p);
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
      // A gross outlier (a reflection, a second line) leaves the surface its neighbours along
      // the line follow: its range differs from their median by more than the plate's walls
      // allow between neighbours.
      double z[2 * kNeighbours];
      int count = 0;
      for (size_t j = i > po.begin + kNeighbours ? i - kNeighbours : po.begin;
           j < std::min<size_t>(po.end, i + kNeighbours + 1); ++j) {
        if (j == i) continue;
        double q[3];
        SensorPointOf(obs.sensor_xz, intrinsics, trig, obs.A(j), obs.v[j], q);
        if (std::isfinite(q[2])) z[count++] = q[2];
      }
      if (count >= kNeighbours) {
        std::nth_element(z, z + count / 2, z + count);
        if (std::abs(p[2] - z[count / 2]) > kOutlierStepMm) continue;
      }
      s.p.emplace_back(p[0], p[1], p[2]);
      s.pose.push_back(pose);
      s.index.push_back(i);
      s.profile.push_back(k);
    }
  }
  return s;
}

Sample EveryNth(const Sample& s, size_t max_points) {
  const size_t stride = std::max<size_t>(1, (s.size() + max_points - 1) / max_points);
  Sample out;
  out.R = s.R;
  out.t = s.t;
  out.centre = s.centre;
  for (size_t k = 0; k < s.size(); k += stride) {
    out.p.push_back(s.p[k]);
    out.pose.push_back(s.pose[k]);
    out.index.push_back(s.index[k]);
    out.profile.push_back(s.profile[k]);
  }
  return out;
}

Mat3 ExpRotation(const Vec3& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Mat3::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

double AngleBetweenDeg(const Mat3& a, const Mat3& b) {
  const double c = std::clamp(0.5 * ((a.transpose() * b).trace() - 1.0), -1.0, 1.0);
  return std::acos(c) / kDegToRad;
}

// The hand-eye (Q, t) and the plane n . x = d in centred base coordinates.
struct PlaneFit {
  Mat3 Q = Mat3::Identity();
  Vec3 t = Vec3::Zero();
  Vec3 n = Vec3::UnitZ();
  double d = 0.0;
  double score = 0.0;  // F
};

Vec3 BasePoint(const Sample& s, const PlaneFit& f, size_t k) {
  const int i = s.pose[k];
  return s.R[i] * (f.Q * s.p[k] + f.t) + s.t[i];
}

// The top face's loss of one signed distance r (mm^2) and its IRLS weight.
inline double EnvelopeLoss(double r, double* weight) {
  if (r > 0.0) {
    const double c2 = kAboveScaleMm * kAboveScaleMm;
    *weight = 1.0 / (1.0 + r * r / c2);
    return c2 * std::log1p(r * r / c2);
  }
  const double c2 = kPlaneScaleMm * kPlaneScaleMm;
  *weight = kBelowWeight / (1.0 + r * r / c2);
  return kBelowWeight * c2 * std::log1p(r * r / c2);
}

double EnvelopeScore(const Sample& s, const PlaneFit& f) {
  double sum = 0.0, w;
  for (size_t k = 0; k < s.size(); ++k) {
    const double r = f.n.dot(BasePoint(s, f, k)) - f.d;
    sum += EnvelopeLoss(r, &w);
  }
  return s.size() > 0 ? sum / static_cast<double>(s.size()) : 0.0;
}

// The least-squares plane of the points (centroid and the scatter's smallest eigenvector).
void FitPlanePca(const Sample& s, PlaneFit* f) {
  Vec3 mean = Vec3::Zero();
  for (size_t k = 0; k < s.size(); ++k) mean += BasePoint(s, *f, k);
  mean /= static_cast<double>(std::max<size_t>(1, s.size()));
  Mat3 scatter = Mat3::Zero();
  for (size_t k = 0; k < s.size(); ++k) {
    const Vec3 x = BasePoint(s, *f, k) - mean;
    scatter += x * x.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Mat3> eig(scatter);
  f->n = eig.eigenvectors().col(0).normalized();
  f->d = f->n.dot(mean);
}

// Levenberg-Marquardt on F (iteratively reweighted Gauss-Newton with EnvelopeLoss's weights)
// over the free blocks: w (the rotation of Q), t, and the plane (b1, b2, d).
void RefinePlane(const Sample& s, bool free_q, bool free_t, bool free_plane, int iterations,
                 PlaneFit* f) {
  using Vec9 = Eigen::Matrix<double, 9, 1>;
  using Mat9 = Eigen::Matrix<double, 9, 9>;
  const bool free[9] = {free_q, free_q,     free_q,     free_t,    free_t,
                        free_t, free_plane, free_plane, free_plane};
  f->score = EnvelopeScore(s, *f);
  double lambda = 1e-4;
  for (int it = 0; it < iterations; ++it) {
    Vec3 b1 = f->n.unitOrthogonal();
    Vec3 b2 = f->n.cross(b1);
    Mat9 H = Mat9::Zero();
    Vec9 g = Vec9::Zero();
    for (size_t k = 0; k < s.size(); ++k) {
      const int i = s.pose[k];
      const Vec3 x = BasePoint(s, *f, k);
      const double r = f->n.dot(x) - f->d;
      double w;
      EnvelopeLoss(r, &w);
      const Vec3 m = s.R[i].transpose() * f->n;  // n in the flange frame
      Vec9 J;
      J.segment<3>(0) = s.p[k].cross(f->Q.transpose() * m);
      J.segment<3>(3) = m;
      J(6) = b1.dot(x);
      J(7) = b2.dot(x);
      J(8) = -1.0;
      H.noalias() += w * J * J.transpose();
      g.noalias() += w * r * J;
    }
    for (int a = 0; a < 9; ++a) {
      if (free[a]) continue;
      H.row(a).setZero();
      H.col(a).setZero();
      H(a, a) = 1.0;
      g(a) = 0.0;
    }
    bool improved = false;
    for (int tries = 0; tries < 8 && !improved; ++tries) {
      Mat9 A = H;
      for (int a = 0; a < 9; ++a) A(a, a) += lambda * std::max(H(a, a), 1e-12);
      const Vec9 delta = -A.ldlt().solve(g);
      if (!delta.allFinite()) break;
      PlaneFit trial = *f;
      trial.Q = f->Q * ExpRotation(delta.segment<3>(0));
      trial.t = f->t + delta.segment<3>(3);
      trial.n = (f->n + delta(6) * b1 + delta(7) * b2).normalized();
      trial.d = f->d + delta(8);
      trial.score = EnvelopeScore(s, trial);
      if (trial.score < f->score) {
        const double gain = f->score - trial.score;
        *f = trial;
        lambda = std::max(lambda * 0.3, 1e-9);
        improved = true;
        if (gain < 1e-10 * std::max(1e-3, f->score)) return;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) return;
  }
}

// The top face's residual through the calibration's own chain (model/transform_chain.h):
// Z_R of the point, the height above the plate's top plane, scaled by sqrt(kBelowWeight)
// below it (the asymmetric squares of EnvelopeLoss; a Cauchy loss of scale kAboveScaleMm on
// top). The residual's slope steps from 1 to sqrt(kBelowWeight) at Z_R = 0, where the
// residual itself is 0: its square, the cost, stays C1 (as Huber's loss does).
struct TopFaceCost {
  bool sensor_xz;
  double a, b;
  Rigid3<double> base_from_flange;
  template <typename T>
  bool operator()(const T* intrinsics, const T* hand_eye, const T* plate, T* residual) const {
    T p[3];
    PlatePointOf(sensor_xz, intrinsics, hand_eye, plate, base_from_flange, T(a), T(b), p);
    residual[0] = p[2] > T(0.0) ? p[2] : T(std::sqrt(kBelowWeight)) * p[2];
    return true;
  }
};

// Refines the intrinsics that are free, the hand-eye (if searched) and the plate's top plane
// (its RX, RY and Z; X, Y and RZ move the plate in its own plane, which the top face cannot
// see) on the top-face residuals; the cost per point.
double RefineWithIntrinsics(const Observations& obs, const Sample& sample, const ParamFlags& free,
                            bool hand_eye, bool plate, int threads, ParamVector* values) {
  ceres::Problem::Options problem_options;
  ceres::Problem problem(problem_options);
  double* intrinsics = values->data() + kIntrinsicOffset;
  double* flange_from_sensor = values->data() + kHandEyeOffset;
  double* base_from_plate = values->data() + kPlateOffset;
  for (size_t j = 0; j < sample.size(); ++j) {
    const size_t i = sample.index[j];
    auto* cost =
        new ceres::AutoDiffCostFunction<TopFaceCost, 1, kNumIntrinsics, kPoseSize, kPoseSize>(
            new TopFaceCost{obs.sensor_xz, obs.A(i), obs.v[i],
                            obs.profiles[sample.profile[j]].base_from_flange});
    problem.AddResidualBlock(cost, new ceres::CauchyLoss(kAboveScaleMm), intrinsics,
                             flange_from_sensor, base_from_plate);
  }
  std::vector<int> fixed_intrinsics;
  for (int i = 0; i < kNumIntrinsics; ++i) {
    // The scale factors and theta stay (theta is the hand-eye rotation's twin).
    if (!free[i] || i == kTheta || i == kDU || i == kDV) fixed_intrinsics.push_back(i);
  }
  if (static_cast<int>(fixed_intrinsics.size()) == kNumIntrinsics) {
    problem.SetParameterBlockConstant(intrinsics);
  } else {
    problem.SetManifold(intrinsics, new ceres::SubsetManifold(kNumIntrinsics, fixed_intrinsics));
  }
  if (!hand_eye) problem.SetParameterBlockConstant(flange_from_sensor);
  if (plate) {
    problem.SetManifold(base_from_plate, new ceres::SubsetManifold(kPoseSize, {0, 1, 5}));
  } else {
    problem.SetParameterBlockConstant(base_from_plate);
  }
  ceres::Solver::Options options;
  options.max_num_iterations = 50;
  options.num_threads = ResolveThreads(threads);
  options.linear_solver_type = ceres::DENSE_QR;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (!summary.IsSolutionUsable()) return kDegenerate;
  return summary.final_cost / static_cast<double>(std::max<size_t>(1, sample.size()));
}

// The grid over SO(3): Z_S along Fibonacci directions, each with kGridRolls rolls.
std::vector<Mat3> RotationGrid() {
  std::vector<Mat3> grid;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int a = 0; a < kGridDirections; ++a) {
    const double z = 1.0 - (2.0 * a + 1.0) / kGridDirections;
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    const Vec3 zs(rho * std::cos(golden * a), rho * std::sin(golden * a), z);
    const Vec3 x0 = zs.unitOrthogonal();
    const Vec3 y0 = zs.cross(x0);
    for (int b = 0; b < kGridRolls; ++b) {
      const double phi = 2.0 * kPi * b / kGridRolls;
      Mat3 Q;
      Q.col(0) = std::cos(phi) * x0 + std::sin(phi) * y0;
      Q.col(1) = -std::sin(phi) * x0 + std::cos(phi) * y0;
      Q.col(2) = zs;
      grid.push_back(Q);
    }
  }
  return grid;
}

// The mean |cos| of the angle between the plate's normal and the laser sheet's normal X_S.
// A triangulation sensor's sheet cuts the surface it measures steeply; a sheet lying in the
// plate's plane (|cos| near 1) is the degenerate fit in which every profile of a scan, the
// line turned along the scan's motion, lies in one plane (solver/auto_start.h).
double SheetInPlane(const Sample& s, const PlaneFit& f) {
  double sum = 0.0;
  for (const Mat3& R : s.R) sum += std::abs(f.n.dot(R * f.Q.col(0)));
  return s.R.empty() ? 1.0 : sum / static_cast<double>(s.R.size());
}

// n pointing from the plate towards the sensors.
void OrientTowardsSensors(const Sample& s, PlaneFit* f) {
  double side = 0.0;
  for (size_t i = 0; i < s.R.size(); ++i) side += f->n.dot(s.R[i] * f->t + s.t[i]) - f->d;
  if (side < 0.0) {
    f->n = -f->n;
    f->d = -f->d;
  }
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

struct PlateCandidate {
  Vec3 x_axis, y_axis;        // X_R, Y_R (centred base coordinates)
  double cx = 0.0, cy = 0.0;  // the centre along them
  double z0 = 0.0;            // the top face's height along n
  double score = 0.0;
};

// An axis in the plane of normal n: the base's X_B projected into it (Y_B where X_B is
// nearly along n), so that a plate pose built on it stays far from RY = +-90 deg, where the
// xyz_fixed_deg angles could no longer tilt the plane both ways.
Vec3 InPlaneAxis(const Vec3& n) {
  Vec3 e1 = Vec3::UnitX() - n.x() * n;
  if (e1.norm() < 0.3) e1 = Vec3::UnitY() - n.y() * n;
  return e1.normalized();
}

// PlaneFit <-> the parameter vector: the hand-eye pose is (Q, t); the plate's pose has Z_R = n
// and its origin on the plane (its in-plane axes arbitrary until step 2).
PlaneFit FitOfValues(const ParamVector& values, const Vec3& centre) {
  PlaneFit f;
  const Rigid3<double> he = RigidFromPose(values.data() + kHandEyeOffset);
  f.Q = Eigen::Map<const RowMat3>(he.R);
  f.t = Vec3(he.t);
  const Rigid3<double> pl = RigidFromPose(values.data() + kPlateOffset);
  f.n = Eigen::Map<const RowMat3>(pl.R).col(2);
  f.d = f.n.dot(Vec3(pl.t) - centre);
  return f;
}

void WriteFit(const PlaneFit& f, const Vec3& centre, bool hand_eye, bool plate,
              ParamVector* values) {
  if (hand_eye) {
    Rigid3<double> flange_from_sensor;
    Eigen::Map<RowMat3>(flange_from_sensor.R) = f.Q;
    for (int i = 0; i < 3; ++i) flange_from_sensor.t[i] = f.t(i);
    PoseFromRigid(flange_from_sensor, values->data() + kHandEyeOffset);
  }
  if (plate) {
    Rigid3<double> base_from_plate;
    RowMat3 R;
    R.col(0) = InPlaneAxis(f.n);
    R.col(1) = f.n.cross(R.col(0));
    R.col(2) = f.n;
    Eigen::Map<RowMat3>(base_from_plate.R) = R;
    const Vec3 origin = centre + f.d * f.n;
    for (int i = 0; i < 3; ++i) base_from_plate.t[i] = origin(i);
    PoseFromRigid(base_from_plate, values->data() + kPlateOffset);
  }
}

}  // namespace

std::string AutoStartResult::Describe() const {
  std::ostringstream s;
  if (!failure.empty()) return "no automatic start: " + failure;
  s << "automatic start ("
    << (hand_eye && plate ? "hand-eye and plate"
        : hand_eye        ? "hand-eye"
                          : "plate")
    << ") from " << points << " points in " << seconds << " s";
  if (hand_eye) {
    s << "; hand-eye rotation: " << rotations_scored << " grid rotations scored, "
      << rotations_refined << " refined, top-face cost " << plane_score << " mm^2";
    if (plane_score_second > 0.0) s << " (next distinct " << plane_score_second << ")";
  }
  if (plate) {
    s << "; plate in its plane: groove period contrast " << period_contrast << ", "
      << plate_candidates << " turns and pitch shifts scored, best " << in_plane_score << " (next "
      << in_plane_score_second << "), " << plate_twins << " exact twin"
      << (plate_twins == 1 ? "" : "s") << " (the one with X_R nearest +X_B kept)";
  }
  return s.str();
}

AutoStartResult FindAutoStart(const Observations& obs, const ParamVector& values,
                              const ParamFlags& free, const PlateGeometry& geometry, bool hand_eye,
                              bool plate, int threads) {
  const auto t0 = std::chrono::steady_clock::now();
  AutoStartResult result;
  result.hand_eye = hand_eye;
  result.plate = plate;
  result.values = values;
  auto finish = [&]() {
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
  };
  Sample sample = TakeSample(obs, values);
  result.points = sample.size();
  if (sample.size() < 200) {
    result.failure = "only " + std::to_string(sample.size()) +
                     " usable points, too few to find the plate's top face";
    return finish();
  }

  // The given poses.
  PlaneFit fit = FitOfValues(values, sample.centre);

  // 1. The top face, and the hand-eye if it is to be found: the grid with the intrinsics as
  // given, then the best few refined with the free intrinsics too.
  std::vector<PlaneFit> picked;
  if (hand_eye) {
    const Sample coarse = EveryNth(sample, kGridPoints);
    const std::vector<Mat3> grid = RotationGrid();
    std::vector<PlaneFit> scored(grid.size());
    ParallelFor(grid.size(), threads, [&](size_t begin, size_t end) {
      for (size_t g = begin; g < end; ++g) {
        PlaneFit f = fit;
        f.Q = grid[g];
        f.t = Vec3::Zero();
        if (plate) {
          FitPlanePca(coarse, &f);
          OrientTowardsSensors(coarse, &f);
          RefinePlane(coarse, false, false, true, 3, &f);
        }
        RefinePlane(coarse, false, true, plate, kGridIterations, &f);
        if (SheetInPlane(coarse, f) > kMaxSheetCos) f.score = kDegenerate;
        scored[g] = f;
      }
    });
    result.rotations_scored = static_cast<int>(grid.size());
    std::vector<size_t> order(grid.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return scored[a].score < scored[b].score; });
    for (size_t g : order) {
      if (picked.size() >= static_cast<size_t>(kRefined) || scored[g].score >= kDegenerate) break;
      bool near = false;
      for (const PlaneFit& p : picked) {
        near |= AngleBetweenDeg(p.Q, scored[g].Q) < kRefineSeparationDeg;
      }
      if (!near) picked.push_back(scored[g]);
    }
    if (picked.empty()) {
      result.failure =
          "no hand-eye rotation puts the laser sheet across one plane seen from every scan: "
          "the scans do not show the plate's top face, or the robot poses are not "
          "base_from_flange";
      return finish();
    }
  } else {
    if (plate) {
      FitPlanePca(sample, &fit);
      OrientTowardsSensors(sample, &fit);
      RefinePlane(sample, false, false, true, kRefineIterations, &fit);
    }
    picked.push_back(fit);
  }
  result.rotations_refined = static_cast<int>(picked.size());
  std::vector<ParamVector> refined(picked.size(), values);
  std::vector<double> cost(picked.size(), kDegenerate);
  for (size_t k = 0; k < picked.size(); ++k) {
    RefinePlane(sample, false, hand_eye, plate, kGridIterations, &picked[k]);
    RefinePlane(sample, hand_eye, hand_eye, plate, kRefineIterations, &picked[k]);
    WriteFit(picked[k], sample.centre, hand_eye, plate, &refined[k]);
    cost[k] = RefineWithIntrinsics(obs, sample, free, hand_eye, plate, threads, &refined[k]);
    const PlaneFit after = FitOfValues(refined[k], sample.centre);
    if (SheetInPlane(sample, after) > kMaxSheetCos) cost[k] = kDegenerate;
  }
  const size_t best =
      static_cast<size_t>(std::min_element(cost.begin(), cost.end()) - cost.begin());
  if (cost[best] >= kDegenerate) {
    result.failure =
        "no rotation tried ended in a usable top-face fit (each left the laser sheet in the "
        "plate's plane, or the fit failed): the scans do not show the plate's top face from "
        "several orientations";
    return finish();
  }
  result.plane_score = cost[best];
  for (size_t k = 0; k < picked.size(); ++k) {
    if (k == best || cost[k] >= kDegenerate) continue;
    const Mat3 qa = FitOfValues(refined[k], sample.centre).Q;
    const Mat3 qb = FitOfValues(refined[best], sample.centre).Q;
    if (AngleBetweenDeg(qa, qb) < kDistinctDeg) continue;
    if (result.plane_score_second == 0.0 || cost[k] < result.plane_score_second) {
      result.plane_score_second = cost[k];
    }
  }
  // The rest with the refined intrinsics: the groove depths are then right.
  sample = TakeSample(obs, refined[best]);
  fit = FitOfValues(refined[best], sample.centre);

  // Heights above the plane; the top face and the groove points.
  std::vector<double> h(sample.size());
  std::vector<Vec3> x(sample.size());
  std::vector<double> inlier_h;
  for (size_t k = 0; k < sample.size(); ++k) {
    x[k] = BasePoint(sample, fit, k);
    h[k] = fit.n.dot(x[k]) - fit.d;
    if (std::abs(h[k]) < 5.0 * kPlaneScaleMm) inlier_h.push_back(h[k]);
  }
  if (inlier_h.size() < sample.size() / 4) {
    std::ostringstream w;
    w << "only " << inlier_h.size() << " of " << sample.size()
      << " points lie within 15 mm of one plane at the best hand-eye rotation found: the scans "
         "do not show the plate's top face from several orientations, the intrinsics are far "
         "off, or the robot poses are not base_from_flange";
    result.failure = w.str();
    return finish();
  }

  if (plate) {
    const double top = Percentile(inlier_h, 0.9);
    std::vector<size_t> deep;
    for (size_t k = 0; k < sample.size(); ++k) {
      if (h[k] < top - kDeepMm && h[k] > top - geometry.central_depth - kDeepMm) deep.push_back(k);
    }
    if (deep.size() < 50) {
      result.failure = "only " + std::to_string(deep.size()) +
                       " points lie in grooves below the plate's top face: the scans miss the "
                       "grooves, or the plate geometry is not the one scanned";
      return finish();
    }
    // An in-plane frame (e1, e2) of the plane, e1 along X_B where it can be.
    const Vec3 e1 = InPlaneAxis(fit.n);
    const Vec3 e2 = fit.n.cross(e1);
    std::vector<double> a(sample.size()), b(sample.size());
    for (size_t k = 0; k < sample.size(); ++k) {
      a[k] = e1.dot(x[k]);
      b[k] = e2.dot(x[k]);
    }
    const double omega = 2.0 * kPi / geometry.pitch;
    auto period_power = [&](double psi_deg) {
      const double c = std::cos(psi_deg * kDegToRad), s = std::sin(psi_deg * kDegToRad);
      std::complex<double> sx(0.0, 0.0), sy(0.0, 0.0);
      for (size_t k : deep) {
        const double xr = a[k] * c + b[k] * s, yr = -a[k] * s + b[k] * c;
        sx += std::polar(1.0, omega * xr);
        sy += std::polar(1.0, omega * yr);
      }
      return std::norm(sx) + std::norm(sy);
    };
    const int steps = static_cast<int>(std::lround(90.0 / kYawStepDeg));
    std::vector<double> power(steps);
    ParallelFor(steps, threads, [&](size_t begin, size_t end) {
      for (size_t i = begin; i < end; ++i) power[i] = period_power(i * kYawStepDeg);
    });
    const int peak = static_cast<int>(std::max_element(power.begin(), power.end()) - power.begin());
    const double pm = power[(peak + steps - 1) % steps], p0 = power[peak],
                 pp = power[(peak + 1) % steps];
    const double curvature = pm - 2.0 * p0 + pp;
    const double offset =
        curvature < 0.0 ? std::clamp(0.5 * (pm - pp) / curvature, -0.5, 0.5) : 0.0;
    const double psi = (peak + offset) * kYawStepDeg;
    result.period_contrast = period_power(psi) / (2.0 * static_cast<double>(deep.size()) *
                                                  static_cast<double>(deep.size()));

    // Candidates: four quarter turns x whole-pitch centres over the points' extent.
    std::vector<PlateCandidate> candidates;
    for (int turn = 0; turn < 4; ++turn) {
      const double yaw = (psi + 90.0 * turn) * kDegToRad;
      const Vec3 xa = std::cos(yaw) * e1 + std::sin(yaw) * e2;
      const Vec3 ya = fit.n.cross(xa);
      std::complex<double> sx(0.0, 0.0), sy(0.0, 0.0);
      for (size_t k : deep) {
        sx += std::polar(1.0, omega * xa.dot(x[k]));
        sy += std::polar(1.0, omega * ya.dot(x[k]));
      }
      const double x0 = std::arg(sx) / omega, y0 = std::arg(sy) / omega;
      double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
      for (size_t k = 0; k < sample.size(); ++k) {
        if (std::abs(h[k]) >= 5.0 * kPlaneScaleMm) continue;
        xmin = std::min(xmin, xa.dot(x[k]));
        xmax = std::max(xmax, xa.dot(x[k]));
        ymin = std::min(ymin, ya.dot(x[k]));
        ymax = std::max(ymax, ya.dot(x[k]));
      }
      const double D = geometry.pitch;
      const double xlo = std::min(xmax - 0.5 * geometry.length_x, xmin) - D;
      const double xhi = std::max(xmin + 0.5 * geometry.length_x, xmax) + D;
      const double ylo = std::min(ymax - 0.5 * geometry.width_y, ymin) - D;
      const double yhi = std::max(ymin + 0.5 * geometry.width_y, ymax) + D;
      for (long i = std::lround(std::ceil((xlo - x0) / D)); x0 + i * D <= xhi; ++i) {
        for (long j = std::lround(std::ceil((ylo - y0) / D)); y0 + j * D <= yhi; ++j) {
          PlateCandidate c;
          c.x_axis = xa;
          c.y_axis = ya;
          c.cx = x0 + i * D;
          c.cy = y0 + j * D;
          candidates.push_back(c);
        }
      }
    }
    result.plate_candidates = static_cast<int>(candidates.size());
    const double cap2 = kCapMm * kCapMm;
    const GrooveTable table(geometry);
    ParallelFor(candidates.size(), threads, [&](size_t begin, size_t end) {
      // lift = h - Ref of each point on the footprint, once: its median is the plate's height
      // z0, and e = Ref - (h - z0) = z0 - lift.
      std::vector<double> lift;
      for (size_t c = begin; c < end; ++c) {
        PlateCandidate& cand = candidates[c];
        lift.clear();
        for (size_t k = 0; k < sample.size(); ++k) {
          const double xr = cand.x_axis.dot(x[k]) - cand.cx;
          const double yr = cand.y_axis.dot(x[k]) - cand.cy;
          if (geometry.Contains(xr, yr))
            lift.push_back(h[k] - ExactPlateHeight(geometry, table, xr, yr));
        }
        cand.z0 = Percentile(lift, 0.5);
        double sum = cap2 * static_cast<double>(sample.size() - lift.size());  // off the plate
        for (double l : lift) sum += std::min((cand.z0 - l) * (cand.z0 - l), cap2);
        cand.score = sum / (static_cast<double>(sample.size()) * cap2);
      }
    });
    double best_score = 1e300;
    for (const PlateCandidate& c : candidates) best_score = std::min(best_score, c.score);
    const PlateCandidate* kept = nullptr;
    result.plate_twins = 0;
    result.in_plane_score_second = 1.0;
    for (const PlateCandidate& c : candidates) {
      if (std::abs(c.score - best_score) <= kTwinTolerance) {
        ++result.plate_twins;
        if (kept == nullptr || c.x_axis.x() > kept->x_axis.x() + 1e-12) kept = &c;
      } else {
        result.in_plane_score_second = std::min(result.in_plane_score_second, c.score);
      }
    }
    result.in_plane_score = kept->score;
    Rigid3<double> base_from_plate;
    RowMat3 R;
    R.col(0) = kept->x_axis;
    R.col(1) = kept->y_axis;
    R.col(2) = fit.n;
    Eigen::Map<RowMat3>(base_from_plate.R) = R;
    const Vec3 origin = sample.centre + (fit.d + kept->z0) * fit.n + kept->cx * kept->x_axis +
                        kept->cy * kept->y_axis;
    for (int i = 0; i < 3; ++i) base_from_plate.t[i] = origin(i);
    PoseFromRigid(base_from_plate, result.values.data() + kPlateOffset);
  }
  if (hand_eye) {
    Rigid3<double> flange_from_sensor;
    Eigen::Map<RowMat3>(flange_from_sensor.R) = fit.Q;
    for (int i = 0; i < 3; ++i) flange_from_sensor.t[i] = fit.t(i);
    PoseFromRigid(flange_from_sensor, result.values.data() + kHandEyeOffset);
  }
  return finish();
}

}  // namespace lpcal
