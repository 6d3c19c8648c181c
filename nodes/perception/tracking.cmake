# People tracking and the human remover (paper Sec. 4.1 and 2.3); docs/perception-tracking.md.
navgraph_add_algorithm(NAME perception_tracking
  SOURCES perception/people_tracker.cpp perception/human_remover.cpp
  PUBLIC_LINK navgraph::msgs Eigen3::Eigen
  INCLUDE_DIRS ${NODES_INCLUDE}
  DOMAIN perception ADAPTERS perception/tracker_node.cpp perception/human_remover_node.cpp
  TESTS perception/people_tracker_test.cpp perception/human_remover_test.cpp)
