# drivers/sim/world — the world description and its mesh (world.hpp), the procedural
# city, the mesh builder, props, routes and the top-down picture.
navgraph_add_library(NAME sim_world
  SOURCES world.cpp
  PUBLIC_LINK Eigen3::Eigen
  INCLUDE_DIRS ${SIM_INCLUDE})
