navgraph_add_test(keyframes_test keyframes_test.cpp LIBS navgraph::mapping_slam)
navgraph_add_test(mapper_test mapper_test.cpp LIBS navgraph::mapping_slam)
