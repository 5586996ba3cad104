# Warnings and sanitizers for lpcal's own targets (never -march=native: Debian's Ceres is
# built for plain x86-64 and a different vector ABI breaks Eigen's alignment against it).
add_library(lpcal_options INTERFACE)
add_library(lpcal::options ALIAS lpcal_options)
target_compile_options(lpcal_options INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unused-parameter>)
if(LPCAL_SANITIZE)
  target_compile_options(lpcal_options INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  if(NOT LPCAL_FUZZ)
    # Without use-after-scope poisoning in the test build: it poisons and unpoisons every
    # scoped local on entry and exit, and the autodiff kernels are made of scoped Jets.
    # Measured side by side on one machine (GCC 12, Release): CalibrateTest's
    # DetectionOnlyRecoversTruth 10.9 s without it against 66.8 s with it,
    # FarStartConvergesThroughCoarseStages 12.6 s against 102 s (2.6 s and 2.4 s optimized,
    # unsanitized); the CI run's sanitized calibrate_test took 1,290 s. Heap and stack
    # overflows, use after free, leaks and UBSan are all still checked; the fuzz build of the
    # readers (clang) keeps use-after-scope.
    target_compile_options(lpcal_options INTERFACE -fno-sanitize-address-use-after-scope)
  endif()
  # Eigen switches to its own aligned malloc when it sees __SANITIZE_ADDRESS__, while
  # Debian's (unsanitized) Ceres uses plain malloc: matrices allocated on one side and freed
  # on the other then corrupt the heap (seen in GradientChecker's ProbeResults). Keep plain
  # malloc on our side too, as glibc already aligns to 16 bytes on x86-64.
  target_compile_definitions(lpcal_options INTERFACE EIGEN_MALLOC_ALREADY_ALIGNED=1)
  target_link_options(lpcal_options INTERFACE -fsanitize=address,undefined)
endif()
if(LPCAL_FUZZ)
  # Coverage feedback for libFuzzer in all of our code; the fuzz targets link libFuzzer itself.
  target_compile_options(lpcal_options INTERFACE -fsanitize=fuzzer-no-link)
endif()
