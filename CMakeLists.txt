cmake_minimum_required(VERSION 3.16)
project(lpcal VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Autodiff with wide Jets is ~100x slower at -O0: optimized by default, tests included.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LPCAL_BUILD_TESTS "Build the tests" ON)
option(LPCAL_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(LPCAL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LPCAL_FUZZ "Build the libFuzzer targets of the readers (clang; implies LPCAL_SANITIZE)" OFF)
if(LPCAL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LPCAL_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(LPCAL_SANITIZE ON CACHE BOOL "" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(LpcalCompilerOptions)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Ceres 2.0 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(glog REQUIRED)
find_package(gflags REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(Threads REQUIRED)
find_package(PNG REQUIRED)
find_package(simdjson 3.0 REQUIRED)  # the scans reader (io/scans_simdjson.h)

include(GNUInstallDirs)
add_subdirectory(model)
add_subdirectory(io)
add_subdirectory(solver)
add_subdirectory(tools)

if(LPCAL_FUZZ)
  add_subdirectory(test/fuzz)
endif()

if(LPCAL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(test)
endif()

# Install and export: a user's CMake project can find_package(lpcal) and link lpcal::solver.
include(CMakePackageConfigHelpers)
install(EXPORT lpcalTargets NAMESPACE lpcal:: FILE lpcalTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lpcal)
configure_package_config_file(cmake/lpcalConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/lpcalConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lpcal)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lpcalConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lpcalConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/lpcalConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lpcal)
