add_library(lpcal_model parameters.cc plate.cc simulator.cc arm.cc)
add_library(lpcal::model ALIAS lpcal_model)
set_target_properties(lpcal_model PROPERTIES EXPORT_NAME model)
target_include_directories(lpcal_model PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/lpcal>)
target_link_libraries(lpcal_model PUBLIC Ceres::ceres Threads::Threads
                      PRIVATE $<BUILD_INTERFACE:lpcal_options>)
install(TARGETS lpcal_model EXPORT lpcalTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES arm.h column_root.h parameters.h plate.h pose.h profilometer.h scalar.h scan_set.h
              simulator.h transform_chain.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lpcal/model)
