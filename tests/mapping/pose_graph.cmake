# The pose-graph optimiser and its g2o files (nodes/mapping/pose_graph.cmake).
navgraph_add_test(mapping_pose_graph_test ${CMAKE_CURRENT_SOURCE_DIR}/pose_graph_test.cpp
  LIBS navgraph::mapping_pose_graph)
navgraph_add_test(mapping_pose_graph_io_test ${CMAKE_CURRENT_SOURCE_DIR}/pose_graph_io_test.cpp
  LIBS navgraph::mapping_pose_graph)
# `navgraph optimize` on a real file and a bad one.
navgraph_add_test(mapping_optimize_cli_test ${CMAKE_CURRENT_SOURCE_DIR}/optimize_cli_test.cpp
  LIBS navgraph::mapping_pose_graph nlohmann_json::nlohmann_json navgraph_test_support)
add_dependencies(mapping_optimize_cli_test navgraph)
