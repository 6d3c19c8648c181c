navgraph_add_test(mapping_map_builder_test map_builder_test.cpp
  LIBS navgraph::mapping_map navgraph::io)
navgraph_add_test(mapping_keyframe_io_test keyframe_io_test.cpp LIBS navgraph::mapping_map)
