#include "model/parameters.h"

#include <algorithm>
#include <cctype>
#include <vector>

namespace lpcal {

const std::array<ParamInfo, kNumParams>& ParamTable() {
  using G = ParamGroup;
  static const std::array<ParamInfo, kNumParams> kTable = {{
      {"f", "mm", G::kIntrinsic, 8.0, true, 0.1, 0.1},
      // The principal point's defaults: the image centre ((W-1)/2, (H-1)/2) of the paper's 659 x
      // 494 camera under the pixel-centre convention (docs/model.md; Table A1's 329.5, 247 are W/2,
      // H/2). Left out of a configuration, cU and cV take the scans' own image centre
      // (solver/data_checks.h, AdaptToScans).
      {"cU", "pix", G::kIntrinsic, 329.0, false, 0.1, 0.0},
      {"cV", "pix", G::kIntrinsic, 246.5, false, 0.1, 0.0},
      {"alpha", "deg", G::kIntrinsic, 12.0, true, 0.01, 0.1},
      {"theta", "deg", G::kIntrinsic, 0.0, false, 0.01, 0.0},
      {"L", "mm", G::kIntrinsic, 30.0, true, 0.01, 0.1},
      {"k1", "1", G::kIntrinsic, 0.0, true, 0.01, 0.0},
      {"k2", "1", G::kIntrinsic, 0.0, false, 0.01, 0.0},
      {"p1", "1", G::kIntrinsic, 0.0, true, 0.001, 0.0},
      {"p2", "1", G::kIntrinsic, 0.0, true, 0.001, 0.0},
      {"dU", "mm", G::kConstant, 0.0056, false, 0.0001, 0.0},
      {"dV", "mm", G::kConstant, 0.0056, false, 0.0001, 0.0},
      // Scale corrections of a factory-calibrated sensor's x and z (sensor_xz scans): fixed
      // by default; weight and ri in the units of a 1e-4 relative scale.
      {"sx", "1", G::kScale, 1.0, false, 0.0001, 0.0},
      {"sz", "1", G::kScale, 1.0, false, 0.0001, 0.0},
      {"X_SZ", "mm", G::kHandEye, 115.0, true, 1.0, 1.0},
      {"Y_SZ", "mm", G::kHandEye, 0.0, true, 1.0, 1.0},
      {"Z_SZ", "mm", G::kHandEye, 220.0, true, 1.0, 1.0},
      {"RX_SZ", "deg", G::kHandEye, 7.6, true, 0.1, 1.0},
      {"RY_SZ", "deg", G::kHandEye, -12.0, true, 0.1, 1.0},
      {"RZ_SZ", "deg", G::kHandEye, -130.0, true, 0.1, 1.0},
      {"X_BR", "mm", G::kPlate, 107.3, true, 1.0, 0.0},
      {"Y_BR", "mm", G::kPlate, 1153.0, true, 1.0, 0.0},
      {"Z_BR", "mm", G::kPlate, -239.3, true, 1.0, 0.0},
      {"RX_BR", "deg", G::kPlate, 0.0, true, 1.0, 0.0},
      {"RY_BR", "deg", G::kPlate, 0.0, true, 1.0, 0.0},
      {"RZ_BR", "deg", G::kPlate, 0.0, true, 1.0, 0.0},
  }};
  return kTable;
}

std::optional<int> FindParam(std::string_view name) {
  const auto& table = ParamTable();
  for (int i = 0; i < kNumParams; ++i) {
    if (name == table[i].name) return i;
  }
  return std::nullopt;
}

namespace {
int EditDistance(std::string_view a, std::string_view b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (same ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
}  // namespace

std::string NearestParamName(std::string_view name) {
  const auto& table = ParamTable();
  int best = 0;
  int best_distance = EditDistance(name, table[0].name);
  for (int i = 1; i < kNumParams; ++i) {
    const int d = EditDistance(name, table[i].name);
    if (d < best_distance) {
      best_distance = d;
      best = i;
    }
  }
  return table[best].name;
}

ParamVector DefaultParamValues() {
  ParamVector v{};
  for (int i = 0; i < kNumParams; ++i) v[i] = ParamTable()[i].default_value;
  return v;
}

ParamFlags DefaultOptimizeFlags() {
  ParamFlags f{};
  for (int i = 0; i < kNumParams; ++i) f[i] = ParamTable()[i].default_optimize;
  return f;
}

}  // namespace lpcal
