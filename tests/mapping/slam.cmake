navgraph_add_test(mapping_keyframes_test keyframes_test.cpp LIBS navgraph::mapping_slam)
navgraph_add_test(mapping_mapper_test mapper_test.cpp LIBS navgraph::mapping_slam)
