# Algorithm libraries (no engine) and their node adapters (the only files that also
# link the engine), one pair per domain. Headers are included as "<domain>/<file>.hpp".
set(NODES_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR})

# Each domain: its node library navgraph::<domain>_nodes (register.cpp, the one list of its
# node types), then one navgraph_add_algorithm per algorithm library with its adapters and
# its tests (cmake/NavgraphHelpers.cmake; docs/architecture.md).
navgraph_add_domain(perception REGISTER perception/register.cpp LINK navgraph::perception
  INCLUDE_DIRS ${NODES_INCLUDE})
navgraph_add_domain(io REGISTER io/register.cpp LINK navgraph::io INCLUDE_DIRS ${NODES_INCLUDE})
navgraph_add_domain(localization REGISTER localization/register.cpp LINK navgraph::localization
  INCLUDE_DIRS ${NODES_INCLUDE})
navgraph_add_domain(mapping REGISTER mapping/register.cpp INCLUDE_DIRS ${NODES_INCLUDE})

# The digital map: OpenStreetMap buildings and streets in a local frame (paper Sec. 3).
include(digital_map/digital_map.cmake)

# Min-max ground removal (paper Sec. 4.2).
navgraph_add_algorithm(NAME perception
  SOURCES perception/ground_removal.cpp
  PUBLIC_LINK navgraph::msgs Eigen3::Eigen
  INCLUDE_DIRS ${NODES_INCLUDE}
  DOMAIN perception ADAPTERS perception/ground_removal_node.cpp
  TESTS ground_removal_test.cpp)

# The perception algorithms of paper Sec. 4.1-4.2, one library each (perception/*.cmake):
# clustering and split, human features, SVM classifier, tracking and human removal,
# obstacle grid.
include(perception/clustering.cmake)
include(perception/features.cmake)
include(perception/classifier.cmake)
include(perception/tracking.cmake)
include(perception/obstacle_grid.cmake)
include(perception/recognition.cmake)
include(perception/dataset.cmake)
include(perception/tools.cmake)

# Point cloud files (PCD, PLY) through PCL, whose headers stay inside cloud_io.cpp.
navgraph_add_algorithm(NAME io
  SOURCES io/cloud_io.cpp
  PUBLIC_LINK navgraph::msgs
  PRIVATE_LINK pcl_io pcl_common
  INCLUDE_DIRS ${NODES_INCLUDE}
  DOMAIN io ADAPTERS io/cloud_source_node.cpp io/cloud_sink_node.cpp
  TESTS cloud_io_test.cpp TEST_LIBS pcl_io pcl_common)
target_include_directories(navgraph_io PRIVATE ${PCL_INCLUDE_DIRS})

# TUM trajectory files, Eigen only: the simulator's ground truth, the mapping's trajectory,
# navgraph eval.
navgraph_add_algorithm(NAME io_tum
  SOURCES io/tum.cpp
  PUBLIC_LINK Eigen3::Eigen
  INCLUDE_DIRS ${NODES_INCLUDE}
  TESTS mapping/tum_test.cpp)

# Dead reckoning (paper Sec. 3) and the revolution deskew.
navgraph_add_algorithm(NAME localization
  SOURCES localization/deskew.cpp localization/dead_reckoning.cpp
  PUBLIC_LINK navgraph::msgs
  INCLUDE_DIRS ${NODES_INCLUDE}
  DOMAIN localization
  ADAPTERS localization/deskew_node.cpp localization/dead_reckoning_node.cpp
  TESTS deskew_test.cpp dead_reckoning_test.cpp TEST_LIBS navgraph::odometry)

# Localization on the digital map (paper Sec. 3): the azimuth from a Gaussian map of the
# static cloud's wall normals (Sec. 3.1) and the wall matcher of Eq. 1 (Sec. 3.2); the
# run's picture (OpenCV inside render.cpp).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
navgraph_add_algorithm(NAME localization_map
  SOURCES localization/gaussian_azimuth.cpp localization/wall_matcher.cpp
    localization/localizer.cpp localization/render.cpp
  PUBLIC_LINK navgraph::msgs navgraph::digital_map Eigen3::Eigen
  PRIVATE_LINK opencv_core opencv_imgproc opencv_imgcodecs
  INCLUDE_DIRS ${NODES_INCLUDE}
  DOMAIN localization ADAPTERS localization/localizer_node.cpp
  ADAPTER_LINK navgraph::io_tum nlohmann_json::nlohmann_json
  TESTS localization/gaussian_azimuth_test.cpp localization/wall_matcher_test.cpp
    localization/localizer_test.cpp)
target_include_directories(navgraph_localization_map SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The mapping algorithms of paper Sec. 2.3 and 5, one library each (mapping/*.cmake):
# the pose graph and its solver, ICP, keyframes and loop closure, the map builder,
# merging of partial maps, evaluation against ground truth. docs/mapping.md.
include(mapping/pose_graph.cmake)
include(mapping/icp.cmake)
include(mapping/slam.cmake)
include(mapping/map.cmake)
include(mapping/merge.cmake)
include(mapping/eval.cmake)
include(mapping/tools.cmake)

# The composition root (register_all.hpp): every shipped node type, for the CLI and for
# tests and downstream projects that use the real registry ...
add_library(navgraph_nodes INTERFACE)
add_library(navgraph::nodes ALIAS navgraph_nodes)
set_target_properties(navgraph_nodes PROPERTIES EXPORT_NAME nodes)
target_link_libraries(navgraph_nodes INTERFACE navgraph::io_nodes navgraph::perception_nodes
  navgraph::localization_nodes navgraph::velodyne_nodes navgraph::nmea_nodes
  navgraph::odometry_nodes navgraph::sim_nodes navgraph::mapping_nodes navgraph::cli)
target_include_directories(navgraph_nodes INTERFACE $<BUILD_INTERFACE:${NODES_INCLUDE}>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/drivers> $<INSTALL_INTERFACE:include/navgraph>)
install(TARGETS navgraph_nodes EXPORT navgraphTargets)

# ... and every verb, for the navgraph binary only.
add_library(navgraph_commands INTERFACE)
add_library(navgraph::commands ALIAS navgraph_commands)
target_link_libraries(navgraph_commands INTERFACE navgraph::cli navgraph::sim_tools
  navgraph::perception_tools navgraph::mapping_tools)

add_executable(navgraph main.cpp)
target_link_libraries(navgraph PRIVATE navgraph::nodes navgraph::commands)
navgraph_set_target_properties(navgraph)
# The binary sits at the top of the build tree: build/navgraph.
set_target_properties(navgraph PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS navgraph RUNTIME DESTINATION bin)
