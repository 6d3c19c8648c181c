# drivers/sim/core — the ray caster (Embree), the simulated HDL-32E, the simulator loop,
# scenarios and the outputs (log writer, live server); sim_nodes: the drivers.sim node.
find_package(embree 3 REQUIRED CONFIG)

navgraph_add_library(NAME sim_core
  SOURCES core/raycast.cpp core/lidar.cpp core/ground_truth.cpp core/simulator.cpp
          core/scenario.cpp core/messages.cpp core/log_writer.cpp core/live_server.cpp
  PUBLIC_LINK navgraph::sim_world navgraph::sim_mesh navgraph::sim_osm navgraph::sim_crowd
              navgraph::sim_robot navgraph::velodyne Eigen3::Eigen
  PRIVATE_LINK embree TBB::tbb navgraph::mapping_tum navgraph::log navgraph::net navgraph::nmea navgraph::odometry yaml-cpp
               nlohmann_json::nlohmann_json
  INCLUDE_DIRS ${SIM_INCLUDE})

navgraph_add_library(NAME sim_nodes
  SOURCES core/sim_nodes.cpp
  PUBLIC_LINK navgraph::sim_core navgraph::engine)
