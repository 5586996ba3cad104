add_executable(lpcal lpcal.cc args.cc common.cc command_table.cc cmd_simulate.cc cmd_calibrate.cc
                     cmd_reconstruct.cc cmd_bench.cc cmd_init_config.cc
                     cmd_compare.cc cmd_montecarlo.cc cmd_locate.cc
                     cmd_report.cc cmd_import.cc cmd_plan.cc cmd_verify.cc)
target_link_libraries(lpcal PRIVATE lpcal_io lpcal_solver lpcal_model glog::glog lpcal_options)
install(TARGETS lpcal EXPORT lpcalTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
