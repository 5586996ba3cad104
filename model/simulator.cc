#include "model/simulator.h"

#include <ceres/jet.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "model/profilometer.h"

namespace lpcal {

ParamVector PaperTruth() {
  ParamVector p = DefaultParamValues();
  p[kF] = 8.386;
  p[kCU] = 329.0;
  p[kCV] = 247.0;
  p[kAlpha] = 12.08;
  p[kTheta] = 0.0;
  p[kL] = 29.88;
  p[kK1] = 0.0653;
  p[kK2] = 0.0;
  p[kP1] = 0.0;
  p[kP2] = -0.0099;
  p[kDU] = 0.0056;
  p[kDV] = 0.0056;
  p[kXSZ] = 112.64;
  p[kYSZ] = 5.81;
  p[kZSZ] = 220.50;
  p[kRXSZ] = 4.169;
  p[kRYSZ] = -14.879;
  p[kRZSZ] = -135.043;
  p[kXBR] = 106.91;
  p[kYBR] = 1152.88;
  p[kZBR] = -239.73;
  p[kRXBR] = -1.124;
  p[kRYBR] = 0.477;
  p[kRZBR] = 0.504;
  return p;
}

std::vector<ScanPlanEntry> PaperScanPlan() {
  std::vector<ScanPlanEntry> plan;
  struct Orientation {
    const char* name;
    double rx, ry;
  };
  const Orientation orientations[] = {
      {"level", 0, 0}, {"rx+10", 10, 0}, {"rx-10", -10, 0}, {"ry+5", 0, 5}, {"ry-5", 0, -5}};
  for (double standoff : {75.0, 100.0, 125.0}) {
    for (const Orientation& o : orientations) {
      char id[32];
      std::snprintf(id, sizeof(id), "d%03d_%s", static_cast<int>(standoff), o.name);
      plan.push_back({id, standoff, o.rx, o.ry});
    }
  }
  return plan;
}

SimulationOptions PresetOptions(const std::string& preset) {
  SimulationOptions o;
  o.truth = PaperTruth();
  o.plan = PaperScanPlan();
  if (preset == "paper") {
    // docs/model.md: robot 0.1 mm and 0.01 deg per scan, 0.02 mm jitter; sigma_v 0.1 px.
  } else if (preset == "cnc") {
    o.robot_translation_mm = 0.01;
    o.robot_rotation_deg = 0.001;
    o.robot_jitter_mm = 0.002;
  } else if (preset == "detection-only" || preset == "arm") {
    o.robot_translation_mm = 0.0;
    o.robot_rotation_deg = 0.0;
    o.robot_jitter_mm = 0.0;
    o.arm = preset == "arm";
  } else {
    throw std::invalid_argument("unknown preset '" + preset +
                                "' (known: paper, cnc, detection-only, arm)");
  }
  return o;
}

std::string SimulationOptions::Check() const {
  std::ostringstream err;
  const std::string plate_error = plate.Check();
  if (!plate_error.empty()) err << plate_error;
  if (width < 2 || height < 2) err << "image size must be at least 2 x 2; ";
  if (profiles_per_scan < 1) err << "profiles per scan must be >= 1; ";
  if (!(step_mm > 0.0)) err << "profile step must be > 0; ";
  if (plan.empty() && poses.empty()) err << "the scan plan is empty; ";
  if (!poses.empty() && scan_ids.size() != poses.size()) err << "one id per scan of poses; ";
  for (const std::vector<Rigid3<double>>& scan : poses) {
    if (scan.empty()) err << "a scan of poses has no profile; ";
  }
  if (!(sigma_v_px >= 0.0) || !(robot_translation_mm >= 0.0) || !(robot_rotation_deg >= 0.0) ||
      !(robot_jitter_mm >= 0.0)) {
    err << "noise levels must be >= 0; ";
  }
  if (arm && (robot_translation_mm != 0.0 || robot_rotation_deg != 0.0 || robot_jitter_mm != 0.0)) {
    err << "the arm's error replaces the per-scan rigid error, which must then be 0; ";
  }
  if (arm && !(arm_errors.joint_offset_deg >= 0.0 && arm_errors.link_mm >= 0.0 &&
               arm_errors.twist_deg >= 0.0 && arm_errors.joint_noise_deg >= 0.0)) {
    err << "the arm's errors must be >= 0; ";
  }
  if (!(outlier_fraction >= 0.0 && outlier_fraction <= 1.0) ||
      !(dropout_fraction >= 0.0 && dropout_fraction <= 1.0)) {
    err << "outlier and dropout fractions must lie in [0, 1]; ";
  }
  if (!(truth[kF] > 0.0) || !(truth[kL] > 0.0) || !(truth[kAlpha] > 0.0 && truth[kAlpha] < 90.0)) {
    err << "true f and L must be > 0 and alpha in (0, 90) deg; ";
  }
  return err.str();
}

bool InvertDistortion(const double* intrinsics, double x_ud, double y_ud, double* x, double* y) {
  using J = ceres::Jet<double, 2>;
  J intr[kNumIntrinsics];
  for (int i = 0; i < kNumIntrinsics; ++i) intr[i] = J(intrinsics[i]);
  double xs = x_ud, ys = y_ud;
  for (int it = 0; it < 50; ++it) {
    J xo, yo;
    CorrectDistortion(intr, J(xs, 0), J(ys, 1), &xo, &yo);
    const double fx = xo.a - x_ud, fy = yo.a - y_ud;
    const double a = xo.v[0], b = xo.v[1], c = yo.v[0], d = yo.v[1];
    const double det = a * d - b * c;
    if (!(std::abs(det) > 1e-12)) return false;
    const double dx = (d * fx - b * fy) / det;
    const double dy = (-c * fx + a * fy) / det;
    xs -= dx;
    ys -= dy;
    if (std::abs(dx) + std::abs(dy) < 1e-17) break;
  }
  double xc, yc;
  CorrectDistortion(intrinsics, xs, ys, &xc, &yc);
  *x = xs;
  *y = ys;
  return std::abs(xc - x_ud) + std::abs(yc - y_ud) < 1e-13;
}

namespace {

struct Interval {
  double start, end;
  int kind;  // 0: above the top plane, 1: outside the plate's outline, 2: inside a groove
};

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

double FirstMaterialHit(const PlateGeometry& plate, const double* o, const double* d, double t_min,
                        double t_max, bool* on_top) {
  Interval air[64];
  int n = 0;
  auto add = [&](double s, double e, int kind) {
    if (e > s && n < 64) air[n++] = {s, e, kind};
  };
  // z >= 0 is air; the part of the ray below the top plane is [below_start, below_end].
  double below_start = t_min, below_end = t_max;
  if (d[2] != 0.0) {
    const double tz = -o[2] / d[2];
    if (d[2] < 0.0) {
      add(-kInf, tz, 0);
      below_start = std::max(below_start, tz);
    } else {
      add(tz, kInf, 0);
      below_end = std::min(below_end, tz);
    }
  } else if (o[2] >= 0.0) {
    return -1.0;
  }
  if (below_start >= below_end) return -1.0;
  // Outside the plate's outline is air.
  const double half[2] = {0.5 * plate.length_x, 0.5 * plate.width_y};
  for (int a = 0; a < 2; ++a) {
    if (d[a] == 0.0) {
      if (std::abs(o[a]) > half[a]) return -1.0;
      continue;
    }
    const double t_pos = (half[a] - o[a]) / d[a];
    const double t_neg = (-half[a] - o[a]) / d[a];
    if (d[a] > 0.0) {
      add(t_pos, kInf, 1);
      add(-kInf, t_neg, 1);
    } else {
      add(-kInf, t_pos, 1);
      add(t_neg, kInf, 1);
    }
  }
  // Inside each groove's cylinder (in the plane of its cross-section) is air.
  const int max_index[2] = {plate.MaxIndexX(), plate.MaxIndexY()};
  for (int a = 0; a < 2; ++a) {
    if (max_index[a] < 0) continue;
    const double c0 = o[a] + below_start * d[a], c1 = o[a] + below_end * d[a];
    const double lo = std::min(c0, c1) - plate.central_radius - plate.radius;
    const double hi = std::max(c0, c1) + plate.central_radius + plate.radius;
    const int k_lo = std::max(-max_index[a], static_cast<int>(std::ceil(lo / plate.pitch)));
    const int k_hi = std::min(max_index[a], static_cast<int>(std::floor(hi / plate.pitch)));
    for (int k = k_lo; k <= k_hi; ++k) {
      const bool central = (k == 0);
      const double r = central ? plate.central_radius : plate.radius;
      const double h = central ? plate.central_depth : plate.depth;
      const double pa = o[a] - k * plate.pitch, pz = o[2] - (r - h);
      const double A = d[a] * d[a] + d[2] * d[2];
      if (A == 0.0) continue;
      const double B = 2.0 * (pa * d[a] + pz * d[2]);
      const double C = pa * pa + pz * pz - r * r;
      const double disc = B * B - 4.0 * A * C;
      if (disc <= 0.0) continue;
      const double sq = std::sqrt(disc);
      add((-B - sq) / (2.0 * A), (-B + sq) / (2.0 * A), 2);
    }
  }
  // Sweep: the first t >= t_min that no air interval covers.
  double t = t_min;
  int last_kind = -1;
  for (bool moved = true; moved;) {
    moved = false;
    for (int i = 0; i < n; ++i) {
      if (air[i].start <= t && t < air[i].end) {
        t = air[i].end;
        last_kind = air[i].kind;
        moved = true;
      }
    }
  }
  if (t > t_max) return -1.0;
  *on_top = (last_kind != 1);
  return t;
}

namespace {

struct Sample {
  bool lit = false;      // the ray meets the top surface
  bool visible = false;  // and the camera sees the point
  double p[3] = {0, 0, 0};
  double u = 0, v = 0;
  bool valid() const { return lit && visible; }
};

class ProfileTracer {
 public:
  ProfileTracer(const SimulationOptions& o, const Rigid3<double>& plate_from_camera)
      : o_(o),
        plate_from_camera_(plate_from_camera),
        camera_from_plate_(Inverse(plate_from_camera)) {
    tan_alpha_ = std::tan(o.truth[kAlpha] * kDegToRad);
    const double origin_c[3] = {o.truth[kL], 0.0, 0.0};
    Apply(plate_from_camera_, origin_c, projector_);
  }

  // The laser ray whose ideal image has x_ud = t.
  Sample Evaluate(double t) const {
    Sample s;
    const double* R = plate_from_camera_.R;
    const double dc[3] = {-tan_alpha_, t, 1.0};
    const double d[3] = {R[0] * dc[0] + R[1] * dc[1] + R[2] * dc[2],
                         R[3] * dc[0] + R[4] * dc[1] + R[5] * dc[2],
                         R[6] * dc[0] + R[7] * dc[1] + R[8] * dc[2]};
    bool on_top = false;
    const double th = FirstMaterialHit(o_.plate, projector_, d, 0.0, 1e4, &on_top);
    if (th < 0.0 || !on_top) return s;
    for (int i = 0; i < 3; ++i) s.p[i] = projector_[i] + th * d[i];
    s.lit = true;
    const double* cam = plate_from_camera_.t;
    const double seg[3] = {cam[0] - s.p[0], cam[1] - s.p[1], cam[2] - s.p[2]};
    bool dummy;
    s.visible = FirstMaterialHit(o_.plate, s.p, seg, 1e-9, 1.0, &dummy) < 0.0;
    double pc[3];
    Apply(camera_from_plate_, s.p, pc);
    const double x_ud = pc[1] / pc[2], y_ud = -pc[0] / pc[2];
    double x, y;
    if (!InvertDistortion(o_.truth.data(), x_ud, y_ud, &x, &y)) {
      s.visible = false;
      return s;
    }
    s.u = o_.truth[kCU] + x * o_.truth[kF] / o_.truth[kDU];
    s.v = o_.truth[kCV] + y * o_.truth[kF] / o_.truth[kDV];
    return s;
  }

 private:
  const SimulationOptions& o_;
  Rigid3<double> plate_from_camera_, camera_from_plate_;
  double projector_[3];
  double tan_alpha_;
};

// Per-column outcome of one profile (before noise).
enum class ColumnState : uint8_t { kDetected, kHidden, kOffPlate, kOffImage, kAmbiguous };

struct ProfileResult {
  std::vector<double> v;  // NaN where not detected
  std::vector<ColumnState> state;
};

ProfileResult TraceProfile(const SimulationOptions& o, const Rigid3<double>& plate_from_camera) {
  const int W = o.width;
  ProfileTracer tracer(o, plate_from_camera);
  const double* p = o.truth.data();
  const double scale = p[kDU] / p[kF];
  // Fan range: a little beyond the image's first and last columns.
  const double t_lo = 1.05 * (-1.0 - p[kCU]) * scale - 0.005;
  const double t_hi = 1.05 * (W - p[kCU]) * scale + 0.005;
  const int n = 2 * W;
  std::vector<Sample> samples(n + 1);
  std::vector<double> ts(n + 1);
  for (int j = 0; j <= n; ++j) {
    ts[j] = t_lo + (t_hi - t_lo) * j / n;
    samples[j] = tracer.Evaluate(ts[j]);
  }
  std::vector<int> count(W, 0);
  std::vector<double> v_out(W, std::nan(""));
  std::vector<bool> off_image(W, false);

  auto solve_bracket = [&](double ta, const Sample& sa, double tb, const Sample& sb) {
    const double lo = std::min(sa.u, sb.u), hi = std::max(sa.u, sb.u);
    for (int c = std::max(0, static_cast<int>(std::ceil(lo))); c < W && c < hi; ++c) {
      if (c < lo) continue;
      // Illinois regula falsi on g(t) = u(t) - c.
      double a = ta, b = tb, fa = sa.u - c, fb = sb.u - c;
      double root = std::nan("");
      Sample sr;
      if (fa == 0.0) {
        root = a;
        sr = sa;
      }
      for (int it = 0; it < 100 && std::isnan(root); ++it) {
        const double m = (fb - fa) != 0.0 ? b - fb * (b - a) / (fb - fa) : 0.5 * (a + b);
        const Sample sm = tracer.Evaluate(m);
        if (!sm.valid()) break;
        const double fm = sm.u - c;
        if (std::abs(fm) < 1e-10 || std::abs(b - a) < 1e-16) {
          root = m;
          sr = sm;
          break;
        }
        if ((fm < 0) != (fb < 0)) {
          a = b;
          fa = fb;
        } else {
          fa *= 0.5;
        }
        b = m;
        fb = fm;
      }
      if (std::isnan(root)) continue;
      // The root must lie on a continuous piece of the lit curve, not on a jump.
      const Sample s1 = tracer.Evaluate(root - 1e-10), s2 = tracer.Evaluate(root + 1e-10);
      if (!s1.valid() || !s2.valid()) continue;
      const double jump = std::hypot(s1.p[0] - s2.p[0], s1.p[1] - s2.p[1], s1.p[2] - s2.p[2]);
      if (jump > 1e-5) continue;
      if (sr.v < -0.5 || sr.v > o.height - 0.5) {
        off_image[c] = true;
        continue;
      }
      ++count[c];
      v_out[c] = sr.v;
    }
  };

  for (int j = 0; j < n; ++j) {
    const Sample& a = samples[j];
    const Sample& b = samples[j + 1];
    if (a.valid() && b.valid()) {
      solve_bracket(ts[j], a, ts[j + 1], b);
    } else if (a.valid() != b.valid()) {
      // Find where validity ends, keep the valid part.
      double good = a.valid() ? ts[j] : ts[j + 1], bad = a.valid() ? ts[j + 1] : ts[j];
      Sample sg = a.valid() ? a : b;
      for (int it = 0; it < 60; ++it) {
        const double m = 0.5 * (good + bad);
        const Sample sm = tracer.Evaluate(m);
        if (sm.valid()) {
          good = m;
          sg = sm;
        } else {
          bad = m;
        }
      }
      if (a.valid()) {
        solve_bracket(ts[j], a, good, sg);
      } else {
        solve_bracket(good, sg, ts[j + 1], b);
      }
    }
  }

  ProfileResult out;
  out.v.assign(W, std::nan(""));
  out.state.assign(W, ColumnState::kOffPlate);
  for (int c = 0; c < W; ++c) {
    if (count[c] == 1) {
      out.v[c] = v_out[c];
      out.state[c] = ColumnState::kDetected;
    } else if (count[c] > 1) {
      out.state[c] = ColumnState::kAmbiguous;
    } else if (off_image[c]) {
      out.state[c] = ColumnState::kOffImage;
    } else {
      // Classify by the ray through the column's ideal position.
      const Sample s = tracer.Evaluate((c - p[kCU]) * scale);
      out.state[c] = !s.lit                                 ? ColumnState::kOffPlate
                     : (s.v < -0.5 || s.v > o.height - 0.5) ? ColumnState::kOffImage
                                                            : ColumnState::kHidden;
    }
  }
  return out;
}

}  // namespace

SimulationOutput Simulate(const SimulationOptions& o) {
  const std::string error = o.Check();
  if (!error.empty()) throw std::invalid_argument("simulation options: " + error);
  const int W = o.width;
  const Rigid3<double> base_from_plate = RigidFromPose(o.truth.data() + kPlateOffset);
  const Rigid3<double> flange_from_sensor = RigidFromPose(o.truth.data() + kHandEyeOffset);
  const Rigid3<double> sensor_from_flange = Inverse(flange_from_sensor);
  const Rigid3<double> sensor_from_camera = SensorFromCamera(o.truth.data());

  SimulationOutput out;
  out.scans.width = o.width;
  out.scans.height = o.height;
  const bool given = !o.poses.empty();
  const int n_scans = static_cast<int>(given ? o.poses.size() : o.plan.size());
  out.true_poses.assign(n_scans, std::vector<Rigid3<double>>(o.profiles_per_scan));
  if (given) out.true_poses = o.poses;
  // Profile k of scan s is results[first[s] + k].
  std::vector<size_t> first(n_scans + 1, 0);
  for (int s = 0; s < n_scans; ++s) first[s + 1] = first[s] + out.true_poses[s].size();
  for (int s = 0; s < n_scans && !given; ++s) {
    const int n_prof = o.profiles_per_scan;
    const ScanPlanEntry& e = o.plan[s];
    double rx[9], ry[9], flip[9];
    const double zero = 0.0;
    RotationFromXyzFixedDeg(e.rx_deg, zero, zero, rx);
    RotationFromXyzFixedDeg(zero, e.ry_deg, zero, ry);
    RotationFromXyzFixedDeg(zero, 180.0, zero, flip);
    Rigid3<double> a{}, b{}, c{};
    std::copy(rx, rx + 9, a.R);
    std::copy(ry, ry + 9, b.R);
    std::copy(flip, flip + 9, c.R);
    Rigid3<double> plate_from_sensor = Compose(Compose(a, b), c);
    const double* R = plate_from_sensor.R;
    const double dz = e.standoff_mm - 100.0;  // {S}'s origin lies dz before the surface
    for (int i = 0; i < n_prof; ++i) {
      const double x = (i - 0.5 * (n_prof - 1)) * o.step_mm;
      plate_from_sensor.t[0] = x - dz * R[2];
      plate_from_sensor.t[1] = -dz * R[5];
      plate_from_sensor.t[2] = -dz * R[8];
      out.true_poses[s][i] =
          Compose(Compose(base_from_plate, plate_from_sensor), sensor_from_flange);
    }
  }
  // A 6-axis arm: the planned poses are recorded, the arm takes the flange elsewhere.
  std::vector<std::vector<Rigid3<double>>> recorded;
  if (o.arm) {
    recorded = out.true_poses;
    const Arm nominal = GenericArm();
    std::mt19937_64 cell_rng(o.arm_cell_seed);
    const Arm actual = PerturbedArm(nominal, o.arm_errors, cell_rng);
    std::mt19937_64 joint_rng(o.seed ^ 0x9e3779b97f4a7c15ULL);  // apart from the noise's
    std::normal_distribution<double> normal(0.0, 1.0);
    for (int s = 0; s < n_scans; ++s) {
      // The elbow-up branch with the wrist bent (model/arm.h), each profile's solution from the
      // one before.
      std::vector<JointAngles> joints;
      size_t failed = 0;
      if (!JointsAlongPoses(nominal, recorded[s], kGenericArmBranch, &joints, &failed)) {
        throw std::invalid_argument("the arm cannot reach scan " + std::to_string(s) +
                                    ", profile " + std::to_string(failed));
      }
      for (size_t i = 0; i < recorded[s].size(); ++i) {
        JointAngles moved = joints[i];
        for (double& a : moved) a += o.arm_errors.joint_noise_deg * normal(joint_rng);
        out.true_poses[s][i] = ForwardKinematics(actual, moved);
      }
    }
  }

  // Physics, in parallel over profiles; each profile's result has its own slot.
  std::vector<ProfileResult> results(first[n_scans]);
  const Rigid3<double> plate_from_base = Inverse(base_from_plate);
  std::atomic<size_t> next{0};
  auto worker = [&]() {
    for (size_t k = next++; k < results.size(); k = next++) {
      const size_t s = std::upper_bound(first.begin(), first.end(), k) - first.begin() - 1;
      const size_t i = k - first[s];
      const Rigid3<double>& base_from_flange = out.true_poses[s][i];
      const Rigid3<double> plate_from_camera =
          Compose(Compose(Compose(plate_from_base, base_from_flange), flange_from_sensor),
                  sensor_from_camera);
      results[k] = TraceProfile(o, plate_from_camera);
    }
  };
  int threads = o.threads > 0 ? o.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::max(1, threads);
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();

  // Noise, in one fixed order.
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  SimulationStats& st = out.stats;
  for (int s = 0; s < n_scans; ++s) {
    Scan scan;
    const size_t n_prof = out.true_poses[s].size();
    scan.id = given ? o.scan_ids[s] : o.plan[s].id;
    scan.base_from_flange.resize(n_prof);
    scan.v.assign(n_prof * W, std::nan(""));
    // The scan's rigid error, as the sensor (the robot's tool point) sees it: a rotation
    // about the sensor's origin (base axes) and a translation.
    double offset[6] = {0, 0, 0, 0, 0, 0};
    for (int j = 0; j < 3; ++j) offset[j] = o.robot_translation_mm * normal(rng);
    for (int j = 3; j < 6; ++j) offset[j] = o.robot_rotation_deg * normal(rng);
    Rigid3<double> error_rotation{};
    RotationFromXyzFixedDeg(offset[3], offset[4], offset[5], error_rotation.R);
    for (size_t i = 0; i < n_prof; ++i) {
      Rigid3<double>& pose = scan.base_from_flange[i];
      if (o.arm) {
        pose = recorded[s][i];
      } else {
        const Rigid3<double> base_from_sensor = Compose(out.true_poses[s][i], flange_from_sensor);
        Rigid3<double> with_error = Compose(error_rotation, base_from_sensor);
        for (int j = 0; j < 3; ++j) with_error.t[j] = base_from_sensor.t[j] + offset[j];
        pose = Compose(with_error, sensor_from_flange);
        for (int j = 0; j < 3; ++j) pose.t[j] += o.robot_jitter_mm * normal(rng);
      }
      const ProfileResult& r = results[first[s] + i];
      double* row = scan.Profile(i, W);
      for (int c = 0; c < W; ++c) {
        ++st.columns;
        switch (r.state[c]) {
          case ColumnState::kHidden:
            ++st.hidden;
            continue;
          case ColumnState::kOffPlate:
            ++st.off_plate;
            continue;
          case ColumnState::kOffImage:
            ++st.off_image;
            continue;
          case ColumnState::kAmbiguous:
            ++st.ambiguous;
            continue;
          case ColumnState::kDetected:
            break;
        }
        double v = r.v[c] + o.sigma_v_px * normal(rng);
        if (o.dropout_fraction > 0.0 && uniform(rng) < o.dropout_fraction) {
          ++st.dropouts;
          continue;
        }
        if (o.outlier_fraction > 0.0 && uniform(rng) < o.outlier_fraction) {
          v += o.outlier_amplitude_px * (2.0 * uniform(rng) - 1.0);
          ++st.outliers;
        }
        if (v < -0.5 || v > o.height - 0.5) {
          ++st.off_image;
          continue;
        }
        row[c] = v;
        ++st.detected;
      }
    }
    out.scans.scans.push_back(std::move(scan));
  }
  return out;
}

ScanSet SensorFrameScans(const ScanSet& image_scans, const ParamVector& truth, double scale_error_x,
                         double scale_error_z) {
  if (truth[kTheta] != 0.0) {
    throw std::invalid_argument("sensor-frame scans need theta = 0 (X_S = 0 on the laser plane)");
  }
  if (!(std::abs(scale_error_x) <= 0.1 && std::abs(scale_error_z) <= 0.1)) {
    throw std::invalid_argument("a factory scale error must lie within +-10 %");
  }
  ScanSet out;
  out.points = PointForm::kSensorXz;
  out.pose_convention = image_scans.pose_convention;
  const double* intr = truth.data() + kIntrinsicOffset;
  const SensorTrig<double> trig = SensorTrigOf(intr);
  for (const Scan& in : image_scans.scans) {
    Scan scan;
    scan.id = in.id;
    scan.base_from_flange = in.base_from_flange;
    scan.point_begin.assign(1, 0);
    for (size_t i = 0; i < in.NumProfiles(); ++i) {
      const double* row = in.Profile(i, image_scans.width);
      for (int u = 0; u < image_scans.width; ++u) {
        if (std::isnan(row[u])) continue;
        double p[3];
        SensorPointFromPixel(intr, trig, static_cast<double>(u), row[u], p);
        scan.x.push_back((1.0 + scale_error_x) * p[1]);
        scan.v.push_back((1.0 + scale_error_z) * p[2]);
      }
      scan.point_begin.push_back(static_cast<uint32_t>(scan.v.size()));
    }
    out.scans.push_back(std::move(scan));
  }
  return out;
}

}  // namespace lpcal
