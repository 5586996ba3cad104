// The value part of a scalar that may be a ceres::Jet, for choices that do not change the
// derivative (which groove is nearest, which branch of a C1 spline applies).
#ifndef LPCAL_MODEL_SCALAR_H_
#define LPCAL_MODEL_SCALAR_H_

#include <ceres/jet.h>

namespace lpcal {

inline double ScalarValue(double x) { return x; }

template <typename T, int N>
double ScalarValue(const ceres::Jet<T, N>& x) {
  return ScalarValue(x.a);
}

}  // namespace lpcal

#endif  // LPCAL_MODEL_SCALAR_H_
