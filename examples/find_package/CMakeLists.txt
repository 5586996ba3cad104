# A user's own project that links lpcal after `cmake --install`:
#   cmake -S examples/find_package -B build-consumer -DCMAKE_PREFIX_PATH=<lpcal prefix>
cmake_minimum_required(VERSION 3.16)
project(lpcal_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(lpcal 0.1 REQUIRED)
add_executable(lpcal_consumer main.cc)
target_link_libraries(lpcal_consumer PRIVATE lpcal::io lpcal::solver lpcal::model)
