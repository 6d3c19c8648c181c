# Which clusters go to the human classifier (gates on their shape).
navgraph_add_library(NAME perception_recognition
  SOURCES perception/human_candidates.cpp perception/stacked_merge.cpp
  PUBLIC_LINK navgraph::msgs Eigen3::Eigen
  INCLUDE_DIRS ${NODES_INCLUDE})

# Top-down pictures of clouds, clusters, people and grids (OpenCV inside the .cpp).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
navgraph_add_algorithm(NAME perception_render
  SOURCES perception/top_down.cpp
  PUBLIC_LINK navgraph::msgs
  PRIVATE_LINK ${OpenCV_LIBS}
  INCLUDE_DIRS ${NODES_INCLUDE}
  DOMAIN perception ADAPTERS perception/snapshot_node.cpp)
target_include_directories(navgraph_perception_render SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The per-revolution front of the recognition as one object (training, scores, bench).
navgraph_add_algorithm(NAME perception_frontend
  SOURCES perception/front_end.cpp
  PUBLIC_LINK navgraph::perception navgraph::perception_clustering navgraph::perception_features
    navgraph::perception_recognition navgraph::perception_tracking
  INCLUDE_DIRS ${NODES_INCLUDE}
  DOMAIN perception ADAPTERS perception/cluster_node.cpp
  TESTS perception/recognition_test.cpp
  TEST_LIBS navgraph::perception_dataset navgraph::perception_render ${OpenCV_LIBS})
