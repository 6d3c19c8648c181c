# Tests of drivers/sim/crowd (included by tests/sim/CMakeLists.txt).
navgraph_add_test(crowd_test crowd_test.cpp LIBS navgraph::sim_crowd navgraph::msgs)
