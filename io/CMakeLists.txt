add_library(lpcal_io atomic_file.cc scans_io.cc config_io.cc result_io.cc ply_writer.cc
                     benchmark_io.cc sha256.cc monte_carlo_io.cc png_encode.cc
                     report_html.cc pose_convention.cc json_file.cc json_reader.cc
                     robot_frames.cc import_profiles.cc plan_io.cc verify_io.cc html_util.cc verify_html.cc
                     scans_simdjson.cc file_text.cc git_revision.cc)
add_library(lpcal::io ALIAS lpcal_io)
set_target_properties(lpcal_io PROPERTIES EXPORT_NAME io)
target_link_libraries(lpcal_io PUBLIC lpcal_solver nlohmann_json::nlohmann_json PNG::PNG
                      PRIVATE $<BUILD_INTERFACE:lpcal_options> simdjson::simdjson)
target_compile_definitions(lpcal_io PRIVATE LPCAL_VERSION="${PROJECT_VERSION}")
# The revision at every build, not only at configure (cmake/GitRevision.cmake): the header
# is rewritten only when it changes, so only git_revision.cc recompiles then.
set(LPCAL_REVISION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/io/git_revision.h)
add_custom_target(lpcal_git_revision
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                          -DOUTPUT=${LPCAL_REVISION_HEADER}
                          -P ${PROJECT_SOURCE_DIR}/cmake/GitRevision.cmake
                  BYPRODUCTS ${LPCAL_REVISION_HEADER}
                  COMMENT "git revision for the results' provenance" VERBATIM)
add_dependencies(lpcal_io lpcal_git_revision)
target_include_directories(lpcal_io PRIVATE $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
install(TARGETS lpcal_io EXPORT lpcalTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES import_profiles.h atomic_file.h benchmark_io.h pose_convention.h robot_frames.h json_reader.h json_file.h monte_carlo_io.h png_encode.h report_html.h config_io.h input_error.h ply_writer.h result_io.h scans_io.h
              sha256.h plan_io.h verify_io.h html_util.h verify_html.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lpcal/io)
