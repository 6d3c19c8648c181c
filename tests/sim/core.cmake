navgraph_add_test(sim_lidar_test sim_lidar_test.cpp LIBS navgraph::sim_core navgraph::sim_mesh)
navgraph_add_test(sim_scenario_test sim_scenario_test.cpp LIBS navgraph::sim_core)
navgraph_add_test(sim_run_test sim_run_test.cpp
  LIBS navgraph::sim_core navgraph::log navgraph::net navgraph::velodyne)
