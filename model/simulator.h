// A physical simulator of the paper's set-up: not the model run backwards.
//
// For every profile the true robot pose places the sensor; the laser sheet (the plane
// X_C + Z_C tan(alpha) = L, fanned from the projector at (L, 0, 0) in {C}) is traced ray by
// ray onto the exact plate (box of the plate's size, flat top at Z_R = 0, cylindrical
// grooves); the first surface each ray meets is lit. A lit point is seen when the segment
// from it to the camera centre stays in air (else a groove wall hides it). It is imaged by the
// pinhole camera and the lens distortion; the observed pixel is found by inverting the
// model's correction (Newton). Per image column u the simulator reports the sub-pixel row v
// where the imaged line crosses that column (root of u_obs(ray) = u); a column is missing
// when the crossing is hidden, off the image, off the plate, or when two branches of the
// line cross it (an occlusion edge; a real detector would see two peaks).
//
// Then noise: v += N(0, sigma_v); optional gross outliers (v += U(-a, a)) and dropouts;
// the recorded flange pose is off the true one by a per-scan rigid error that moves the
// sensor's origin (the robot's tool point) by N(0, s_t) mm per axis and turns the sensor
// about that origin by N(0, s_r) deg per axis (base axes, xyz_fixed), plus per-profile
// N(0, s_j) mm jitter of the flange translation; "0.1 mm" is thus the tool point's
// positioning error, as in the paper's GUM budget (u_robot per axis). The physics uses the
// true pose, the file the recorded one. One seed drives every random choice; the physics
// is independent of the thread count and the noise is drawn in one fixed order.
//
// Scan plan: the sensor's {S} sits above the plate with Z_S down, Y_S along Y_R (the line
// across the scan) and the scan moving along +X_R; orientation Rx(rx) Ry(ry) Ry(180 deg) in
// {R}. The central laser ray meets the plate's top plane at (x_i, 0, 0), at Z_S = standoff -
// 100 mm: the stand-off counts from a sensor front 100 mm before {S}'s origin, so 100 mm is
// mid-range (docs/model.md: 75, 100, 125 mm).
#ifndef LPCAL_MODEL_SIMULATOR_H_
#define LPCAL_MODEL_SIMULATOR_H_

#include <cstdint>
#include <string>
#include <vector>

#include "model/arm.h"
#include "model/parameters.h"
#include "model/plate.h"
#include "model/pose.h"
#include "model/scan_set.h"

namespace lpcal {

struct ScanPlanEntry {
  std::string id;
  double standoff_mm = 100.0;
  double rx_deg = 0.0;  // tilt about X_R
  double ry_deg = 0.0;  // tilt about Y_R
};

struct SimulationOptions {
  ParamVector truth{};  // true parameter values
  PlateGeometry plate;
  int width = 659;
  int height = 494;
  int profiles_per_scan = 426;
  double step_mm = 0.28;  // between profiles along X_R
  std::vector<ScanPlanEntry> plan;
  double sigma_v_px = 0.1;
  double robot_translation_mm = 0.1;  // per-scan, per axis (std)
  double robot_rotation_deg = 0.01;   // per-scan, per axis (std)
  double robot_jitter_mm = 0.02;      // per-profile, per axis (std)
  double outlier_fraction = 0.0;
  double outlier_amplitude_px = 20.0;
  double dropout_fraction = 0.0;
  // The robot's error from a 6-axis arm (model/arm.h) in place of the per-scan rigid error
  // above (then 0): the poses recorded are the planned ones, the true ones where
  // GenericArm() perturbed by arm_errors (drawn from arm_cell_seed) takes the flange when its
  // controller solves the planned pose with the nominal kinematics (joint noise from `seed`).
  bool arm = false;
  ArmErrors arm_errors;
  uint64_t arm_cell_seed = 1;
  // Explicit flange poses (base_from_flange) per scan and profile, with the scans' ids: used
  // instead of `plan`, profiles_per_scan and step_mm when not empty (a plan's prediction from
  // a scans file's poses, solver/plan.h).
  std::vector<std::vector<Rigid3<double>>> poses;
  std::vector<std::string> scan_ids;
  uint64_t seed = 1;
  int threads = 0;  // 0: all cores

  // Empty if usable, else what is wrong.
  std::string Check() const;
};

// The paper's fitted values (Table 1, last column; docs/model.md), used as the truth.
ParamVector PaperTruth();
// 3 stand-offs x 5 orientations (docs/model.md).
std::vector<ScanPlanEntry> PaperScanPlan();
// Presets: "paper", "cnc", "detection-only", "arm" (the paper's detection noise, the robot's
// error from a 6-axis arm). Throws std::invalid_argument for others.
SimulationOptions PresetOptions(const std::string& preset);

struct SimulationStats {
  size_t columns = 0;  // profiles x width
  size_t detected = 0;
  size_t hidden = 0;     // lit but hidden from the camera
  size_t off_plate = 0;  // ray missed the top surface
  size_t off_image = 0;  // crossing outside the image rows
  size_t ambiguous = 0;  // two crossings in one column
  size_t outliers = 0;
  size_t dropouts = 0;
};

struct SimulationOutput {
  ScanSet scans;                                        // recorded (noisy) data
  std::vector<std::vector<Rigid3<double>>> true_poses;  // true base_from_flange per scan, profile
  SimulationStats stats;
};

SimulationOutput Simulate(const SimulationOptions& options);

// The same scans as a factory-calibrated profilometer outputs them (sensor_xz,
// docs/formats.md): each detected (u, v) through the true camera model to P_S (with theta =
// 0, X_S = 0 exactly), reported as x = (1 + scale_error_x) Y_S, z = (1 + scale_error_z) Z_S:
// the factory calibration's scale errors. The true scale corrections are then
// sx = 1 / (1 + scale_error_x), sz = 1 / (1 + scale_error_z) (TrueScaleCorrection). Throws
// std::invalid_argument if the truth's theta is not 0 (X_S would not vanish) or an error is
// not within +-10 %.
ScanSet SensorFrameScans(const ScanSet& image_scans, const ParamVector& truth, double scale_error_x,
                         double scale_error_z);
inline double TrueScaleCorrection(double scale_error) { return 1.0 / (1.0 + scale_error); }

// Observed (distorted) normalized coordinates whose correction is (x_ud, y_ud):
// Newton's method on the model's CorrectDistortion. Returns false if it does not converge.
bool InvertDistortion(const double* intrinsics, double x_ud, double y_ud, double* x, double* y);

// First parameter t in [t_min, t_max] where o + t d enters the plate's material, or a
// negative number if none. *on_top is false when it enters through a side face.
double FirstMaterialHit(const PlateGeometry& plate, const double* o, const double* d, double t_min,
                        double t_max, bool* on_top);

}  // namespace lpcal

#endif  // LPCAL_MODEL_SIMULATOR_H_
