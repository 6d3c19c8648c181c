# Sec. 4.2: the local 2D grid of non-traversable cells (height, curvature and material cues)
# and its ROS map_server YAML+PGM files. yaml-cpp stays private (grid_io.cpp only).
navgraph_add_algorithm(NAME perception_grid
  SOURCES perception/obstacle_grid.cpp perception/grid_io.cpp
  PUBLIC_LINK navgraph::msgs Eigen3::Eigen
  PRIVATE_LINK yaml-cpp
  INCLUDE_DIRS ${NODES_INCLUDE}
  DOMAIN perception ADAPTERS perception/obstacle_grid_node.cpp
  TESTS perception/obstacle_grid_test.cpp perception/grid_io_test.cpp TEST_LIBS navgraph::io)
