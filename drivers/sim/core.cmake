# drivers/sim/core — the ray caster (Embree), the simulated HDL-32E, the simulator loop,
# scenarios; sim_nodes: the drivers.sim node (core/sim_node.cpp); sim_tools (tools/):
# `navgraph sim`, its log writer and live server.
find_package(embree 3 REQUIRED CONFIG)

navgraph_add_domain(sim REGISTER core/register.cpp LINK navgraph::sim_core)
navgraph_add_algorithm(NAME sim_core
  SOURCES core/raycast.cpp core/lidar.cpp core/ground_truth.cpp core/simulator.cpp
          core/scenario.cpp core/messages.cpp
  PUBLIC_LINK navgraph::sim_world navgraph::sim_mesh navgraph::sim_osm navgraph::sim_crowd
              navgraph::sim_robot navgraph::velodyne Eigen3::Eigen
  PRIVATE_LINK embree TBB::tbb navgraph::net navgraph::nmea navgraph::odometry navgraph::yaml
               nlohmann_json::nlohmann_json
  INCLUDE_DIRS ${SIM_INCLUDE}
  DOMAIN sim ADAPTERS core/sim_node.cpp)

navgraph_add_library(NAME sim_tools
  SOURCES tools/log_writer.cpp tools/live_server.cpp tools/sim_command.cpp
          tools/register_commands.cpp
  PUBLIC_LINK navgraph::sim_core navgraph::cli
  PRIVATE_LINK navgraph::io_tum navgraph::log navgraph::net navgraph::nmea navgraph::odometry
               CLI11::CLI11 nlohmann_json::nlohmann_json)
