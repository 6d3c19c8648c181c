navgraph_add_test(mapping_nodes_test mapping_nodes_test.cpp
  LIBS navgraph::nodes navgraph::mapping_merge navgraph::mapping_pose_graph navgraph::io_tum navgraph::io
    navgraph_test_support)
add_dependencies(mapping_nodes_test navgraph)
