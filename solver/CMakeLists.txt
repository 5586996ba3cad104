add_library(lpcal_solver calibration_options.cc observations.cc deviation.cc profile_cost.cc compressed_cost.cc closing_step.cc triangular_factor.cc kernel_timing.cc point_loss.cc
                         calibrate.cc lm_calibration.cc reconstruct.cc powell.cc powell_calibration.cc
                         method_benchmark.cc data_checks.cc covariance.cc
                         identifiability.cc monte_carlo.cc simulation_config.cc
                         gum_budget.cc locate.cc report_data.cc types.cc pose_readings.cc
                         pitch_shift.cc auto_start.cc basin_benchmark.cc
                         start_attempts.cc detection_noise.cc gauge.cc plan.cc plan_proposal.cc verify.cc)
add_library(lpcal::solver ALIAS lpcal_solver)
set_target_properties(lpcal_solver PROPERTIES EXPORT_NAME solver)
target_link_libraries(lpcal_solver PUBLIC lpcal_model Ceres::ceres glog::glog
                      PRIVATE $<BUILD_INTERFACE:lpcal_options>)
install(TARGETS lpcal_solver EXPORT lpcalTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES auto_start.h closing_step.h basin_benchmark.h median.h calibrate.h pitch_shift.h pose_readings.h calibration_options.h calibration_result.h lm_calibration.h method.h covariance.h data_checks.h gum_budget.h identifiability.h locate.h monte_carlo.h report_data.h simulation_config.h deviation.h observations.h point_residual.h uniform.h
              method_benchmark.h point_loss.h powell.h powell_calibration.h profile_cost.h start_attempts.h detection_noise.h gauge.h plan.h plan_proposal.h verify.h triangular_factor.h
              reconstruct.h types.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lpcal/solver)
