navgraph_add_test(mapping_nodes_test mapping_nodes_test.cpp
  LIBS navgraph::nodes navgraph::mapping_merge navgraph::mapping_pose_graph navgraph::mapping_tum navgraph::io
    navgraph_test_support)
add_dependencies(mapping_nodes_test navgraph)
