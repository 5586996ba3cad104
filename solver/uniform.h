// Uniform numbers in [0, 1) from a 64-bit Mersenne twister by its top 53 bits: the same on
// every platform (the standard library's distributions are not specified bit for bit). Used
// where lpcal draws starts: Powell's restarts (eq. 16) and the benchmarks' randomized starts.
#ifndef LPCAL_SOLVER_UNIFORM_H_
#define LPCAL_SOLVER_UNIFORM_H_

#include <array>
#include <random>

namespace lpcal {

inline double Uniform01(std::mt19937_64* rng) {
  return static_cast<double>((*rng)() >> 11) * 0x1.0p-53;
}

// A pose's random offset: U(-t, t) on its three translations, then U(-r, r) on its three
// rotations, in that order, all six always drawn (what is drawn after it then does not depend
// on which of them a caller applies). The starts of lpcal bench, --basin and montecarlo.
inline std::array<double, 6> PoseOffset(double t, double r, std::mt19937_64* rng) {
  std::array<double, 6> d;
  for (int k = 0; k < 6; ++k) d[k] = (k < 3 ? t : r) * (2.0 * Uniform01(rng) - 1.0);
  return d;
}

}  // namespace lpcal

#endif  // LPCAL_SOLVER_UNIFORM_H_
