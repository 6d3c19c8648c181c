navgraph_add_test(keyframes_test keyframes_test.cpp LIBS navgraph::mapping_slam)
