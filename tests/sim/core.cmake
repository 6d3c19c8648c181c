navgraph_add_test(sim_lidar_test sim_lidar_test.cpp LIBS navgraph::sim_core navgraph::sim_mesh navgraph::net)
navgraph_add_test(sim_scenario_test sim_scenario_test.cpp LIBS navgraph::sim_core)
navgraph_add_test(sim_run_test sim_run_test.cpp
  LIBS navgraph::sim_tools navgraph::log navgraph::net navgraph::velodyne)
navgraph_add_test(sim_live_test sim_live_test.cpp
  LIBS navgraph::net navgraph::odometry navgraph::velodyne navgraph::mcap
       nlohmann_json::nlohmann_json)
target_include_directories(sim_live_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(sim_live_test navgraph)
navgraph_add_fuzzer(scenario_fuzz scenario_fuzz.cpp LIBS navgraph::sim_core)
