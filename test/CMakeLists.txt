function(lpcal_test name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main lpcal_options)
  add_test(NAME ${name} COMMAND ${name})
endfunction()

lpcal_test(model_test lpcal_model)
lpcal_test(plate_test lpcal_model)
lpcal_test(simulator_test lpcal_solver)
