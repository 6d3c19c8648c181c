# drivers/sim/core — the ray caster (Embree), the simulated sensors, the simulator loop
# and its outputs; sim_nodes: the drivers.sim source node.
find_package(embree 3 REQUIRED CONFIG)

navgraph_add_library(NAME sim_core
  SOURCES core/raycast.cpp core/lidar.cpp core/ground_truth.cpp
  PUBLIC_LINK navgraph::sim_world navgraph::velodyne Eigen3::Eigen
  PRIVATE_LINK embree
  INCLUDE_DIRS ${SIM_INCLUDE})
