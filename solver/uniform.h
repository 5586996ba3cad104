// Uniform numbers in [0, 1) from a 64-bit Mersenne twister by its top 53 bits: the same on
// every platform (the standard library's distributions are not specified bit for bit). Used
// where lpcal draws starts: Powell's restarts (eq. 16) and the benchmark's randomized starts.
#ifndef LPCAL_SOLVER_UNIFORM_H_
#define LPCAL_SOLVER_UNIFORM_H_

#include <random>

namespace lpcal {

inline double Uniform01(std::mt19937_64* rng) {
  return static_cast<double>((*rng)() >> 11) * 0x1.0p-53;
}

}  // namespace lpcal

#endif  // LPCAL_SOLVER_UNIFORM_H_
