function(lpcal_test name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main lpcal_options)
  add_test(NAME ${name} COMMAND ${name})
endfunction()

lpcal_test(model_test lpcal_model)
lpcal_test(plate_test lpcal_model)
lpcal_test(simulator_test lpcal_solver)
lpcal_test(profile_cost_test lpcal_solver)
lpcal_test(compressed_cost_test lpcal_solver)
lpcal_test(closing_step_test lpcal_solver)
lpcal_test(triangular_factor_test lpcal_solver)
lpcal_test(io_test lpcal_io)
lpcal_test(calibrate_test lpcal_solver)
lpcal_test(powell_test lpcal_solver)
lpcal_test(determinism_test lpcal_io)
lpcal_test(covariance_test lpcal_solver)
lpcal_test(locate_test lpcal_solver)
lpcal_test(gum_budget_test lpcal_solver)
lpcal_test(monte_carlo_test lpcal_solver)
lpcal_test(pose_convention_test lpcal_io)
lpcal_test(robot_frames_test lpcal_io)
lpcal_test(pose_readings_test lpcal_io)
lpcal_test(sensor_xz_test lpcal_io)
lpcal_test(import_test lpcal_io)
lpcal_test(pitch_shift_test lpcal_solver)
lpcal_test(auto_start_test lpcal_solver)
lpcal_test(basin_benchmark_test lpcal_solver)
lpcal_test(detection_noise_test lpcal_solver)
lpcal_test(gauge_test lpcal_solver)
lpcal_test(report_data_test lpcal_solver)
lpcal_test(arm_test lpcal_model)
lpcal_test(plan_test lpcal_solver)
lpcal_test(verify_test lpcal_solver)
lpcal_test(plan_proposal_test lpcal_solver)

# find_package(lpcal) from an installed tree. A sanitized lpcal needs the sanitizer runtime in
# the consumer's link too.
set(consumer_link_flags "")
if(LPCAL_SANITIZE)
  set(consumer_link_flags "-fsanitize=address,undefined")
endif()
add_test(NAME find_package_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DCONSUMER_LINK_FLAGS=${consumer_link_flags}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/find_package_work
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/find_package_test.cmake)

# The on-disk defect corpus: each file with its expected message (test/defects/expected.tsv).
add_test(NAME defects_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/defects_test.sh $<TARGET_FILE:lpcal>
                 ${CMAKE_CURRENT_SOURCE_DIR}/defects
                 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/seeds/valid.scans.json
                 ${PROJECT_SOURCE_DIR}/examples/paper/config.json)

# The HTML report, rendered in headless Chromium (scripts/install-deps.sh installs it).
add_test(NAME report_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_test.sh $<TARGET_FILE:lpcal>)

add_test(NAME cli_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:lpcal>)

# The longest tests first (ctest -j runs higher COST first while a fresh clone has no timing
# record of its own): started last, cli_test ran alone for its last 15 minutes under the
# sanitizers. The figures are their CPU seconds relative to each other, not limits.
set_tests_properties(cli_test PROPERTIES COST 1000)
set_tests_properties(calibrate_test PROPERTIES COST 900)
set_tests_properties(auto_start_test PROPERTIES COST 500)
set_tests_properties(powell_test determinism_test covariance_test pose_readings_test
                     PROPERTIES COST 300)

if(LPCAL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(residual_benchmark residual_benchmark.cc)
  target_link_libraries(residual_benchmark PRIVATE lpcal_solver benchmark::benchmark lpcal_options)
endif()
