cmake_minimum_required(VERSION 3.20)
# C is enabled because Debian's PCL config probes VTK/MPI, which need it.
project(navgraph VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(NAVGRAPH_WERROR "Treat warnings as errors (on in CI)" OFF)
set(NAVGRAPH_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined or thread")
option(NAVGRAPH_BUILD_TESTS "Build the tests" ON)
option(NAVGRAPH_BUILD_BENCH "Build the benchmarks" ON)
option(NAVGRAPH_FUZZ "Build the libFuzzer targets (clang only; see scripts/fuzz.sh)" OFF)
set(NAVGRAPH_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH "The shared real data (tests, bench)")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

if(NAVGRAPH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "NAVGRAPH_FUZZ needs clang (CXX=clang++ CC=clang)")
  endif()
  # Coverage instrumentation and ASan+UBSan everywhere; fuzz targets add the driver.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(NavgraphHelpers)

find_package(TBB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
# PCL only for point cloud file I/O; its headers stay inside nodes/io/*.cpp.
find_package(PCL 1.12 REQUIRED COMPONENTS common io segmentation sample_consensus kdtree search)

add_subdirectory(engine)
add_subdirectory(nodes)
add_subdirectory(drivers)

if(NAVGRAPH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(NAVGRAPH_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# ---- install and export the CMake package: find_package(navgraph) ----------------
include(CMakePackageConfigHelpers)
install(DIRECTORY engine/include/ engine/msgs/include/ engine/base/include/ engine/cli/include/
  DESTINATION include)
install(DIRECTORY nodes/ drivers/ DESTINATION include/navgraph FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY engine/log/include/ DESTINATION include)
install(EXPORT navgraphTargets NAMESPACE navgraph:: DESTINATION lib/cmake/navgraph)
configure_package_config_file(cmake/navgraphConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/navgraphConfig.cmake" INSTALL_DESTINATION lib/cmake/navgraph)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/navgraphConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/navgraphConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/navgraphConfigVersion.cmake"
        DESTINATION lib/cmake/navgraph)
