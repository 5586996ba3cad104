// `lpcal-verify/1` (docs/formats.md): the decision of `lpcal verify` (solver/verify.h) with
// its statistics, per scan and for the plate, and the reasons in words; written atomically
// and read back typed.
#ifndef LPCAL_IO_VERIFY_IO_H_
#define LPCAL_IO_VERIFY_IO_H_

#include <array>
#include <string>
#include <vector>

#include "solver/verify.h"

namespace lpcal {

constexpr const char* kVerifyFormat = "lpcal-verify/1";

struct VerifyRecord {
  bool holds = false;
  LikelyCause cause = LikelyCause::kNone;
  double false_alarm = 0.0;
  std::string calibration_path, calibration_sha256, scans_path;
  double dev_mm = 0.0;              // the located fit's
  double calibration_dev_mm = 0.0;  // the calibration's (NaN: none in its file)
  double sigma_v_px = 0.0;
  bool sigma_v_measured = false;
  // Test 1.
  double alpha_consistency = 0.0;
  size_t points = 0;
  double statistic_mm2 = 0.0, expected_mm2 = 0.0, threshold_mm2 = 0.0, p_value = 0.0;
  bool consistent = false;
  struct Scan {
    std::string id;
    size_t points = 0;
    double statistic_mm2 = 0.0, expected_mm2 = 0.0, threshold_mm2 = 0.0, mean_mm = 0.0;
    bool disagrees = false;
  };
  std::vector<Scan> scans;
  // Test 2 (parameters.passed true and dof 0 when the calibration holds no covariance).
  ParameterTest parameters, hand_eye, intrinsics;
  ParamVector parameter_shift{}, parameter_shift_std{};  // NaN where not tested
  // Test 3.
  bool plate_tested = false, plate_in_place = true;
  std::array<double, 6> plate_located{}, plate_shift{}, plate_shift_std{};
  double plate_d2 = 0.0, plate_threshold = 0.0, plate_p_value = 0.0;
  std::vector<std::string> reasons, warnings;
};

VerifyRecord RecordOfVerify(const VerifyResult& result, double calibration_dev_mm);
// Atomically (io/atomic_file.h).
void WriteVerifyFile(const VerifyRecord& record, const std::string& path);
// Throws InputError naming the file and the place of a missing or malformed field.
VerifyRecord ReadVerifyFile(const std::string& path);

}  // namespace lpcal

#endif  // LPCAL_IO_VERIFY_IO_H_
