# Warnings and sanitizers for lpcal's own targets (never -march=native: Debian's Ceres is
# built for plain x86-64 and a different vector ABI breaks Eigen's alignment against it).
add_library(lpcal_options INTERFACE)
add_library(lpcal::options ALIAS lpcal_options)
target_compile_options(lpcal_options INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unused-parameter>)
if(LPCAL_SANITIZE)
  target_compile_options(lpcal_options INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(lpcal_options INTERFACE -fsanitize=address,undefined)
endif()
