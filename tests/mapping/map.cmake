navgraph_add_test(map_builder_test map_builder_test.cpp
  LIBS navgraph::mapping_map navgraph::io)
