# Algorithm libraries (no engine) and their node adapters (the only files that also
# link the engine), one pair per domain. Headers are included as "<domain>/<file>.hpp".
set(NODES_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR})

navgraph_add_library(NAME perception
  SOURCES perception/ground_removal.cpp
  PUBLIC_LINK navgraph::msgs Eigen3::Eigen
  INCLUDE_DIRS ${NODES_INCLUDE})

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

# One adapter file per node type (<kind>_node.cpp), registered by register.cpp.
navgraph_add_library(NAME perception_nodes
  SOURCES perception/register.cpp perception/ground_removal_node.cpp perception/cluster_node.cpp
    perception/svm_node.cpp perception/tracker_node.cpp perception/human_remover_node.cpp
    perception/snapshot_node.cpp perception/obstacle_grid_node.cpp
  PUBLIC_LINK navgraph::perception navgraph::engine
  PRIVATE_LINK navgraph::perception_frontend navgraph::perception_classifier
    navgraph::perception_tracking navgraph::perception_render navgraph::perception_grid)

navgraph_add_library(NAME io
  SOURCES io/cloud_io.cpp
  PUBLIC_LINK navgraph::msgs
  PRIVATE_LINK pcl_io pcl_common
  INCLUDE_DIRS ${NODES_INCLUDE})
target_include_directories(navgraph_io PRIVATE ${PCL_INCLUDE_DIRS})

# TUM trajectory files, Eigen only: the simulator's ground truth, the mapping's trajectory,
# navgraph eval.
navgraph_add_library(NAME io_tum
  SOURCES io/tum.cpp
  PUBLIC_LINK Eigen3::Eigen
  INCLUDE_DIRS ${NODES_INCLUDE})

navgraph_add_library(NAME io_nodes
  SOURCES io/register.cpp io/cloud_source_node.cpp io/cloud_sink_node.cpp
  PUBLIC_LINK navgraph::io navgraph::engine)

# Dead reckoning (paper Sec. 3) and the revolution deskew.
navgraph_add_library(NAME localization
  SOURCES localization/deskew.cpp localization/dead_reckoning.cpp
  PUBLIC_LINK navgraph::msgs
  INCLUDE_DIRS ${NODES_INCLUDE})

navgraph_add_library(NAME localization_nodes
  SOURCES localization/register.cpp localization/deskew_node.cpp
    localization/dead_reckoning_node.cpp
  PUBLIC_LINK navgraph::localization navgraph::engine)

# The mapping algorithms of paper Sec. 2.3 and 5, one library each (mapping/*.cmake):
# the pose graph and its solver, ICP, keyframes and loop closure, the map builder,
# merging of partial maps, evaluation against ground truth. docs/mapping.md.
include(mapping/pose_graph.cmake)
include(mapping/icp.cmake)
include(mapping/slam.cmake)
include(mapping/map.cmake)
include(mapping/merge.cmake)
include(mapping/eval.cmake)
include(mapping/nodes.cmake)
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
