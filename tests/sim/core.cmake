navgraph_add_test(sim_lidar_test sim_lidar_test.cpp LIBS navgraph::sim_core)
