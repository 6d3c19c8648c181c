# The nine shape features of Table 1 (Sec. 4.1) for human recognition from LIDAR clusters.
navgraph_add_algorithm(NAME perception_features
  SOURCES perception/human_features.cpp
  PUBLIC_LINK navgraph::msgs Eigen3::Eigen
  INCLUDE_DIRS ${NODES_INCLUDE}
  TESTS perception/human_features_test.cpp)
