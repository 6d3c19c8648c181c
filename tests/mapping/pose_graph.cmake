# `navgraph optimize` on a real file and a bad one (the optimiser's and its g2o files'
# tests are declared with the library, nodes/mapping/pose_graph.cmake).
navgraph_add_test(mapping_optimize_cli_test ${CMAKE_CURRENT_SOURCE_DIR}/optimize_cli_test.cpp
  LIBS navgraph::mapping_pose_graph nlohmann_json::nlohmann_json navgraph_test_support)
add_dependencies(mapping_optimize_cli_test navgraph)
