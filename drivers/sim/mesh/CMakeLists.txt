# drivers/sim/mesh — the world mesh the LIDAR is ray-cast against, built from a
# WorldDescription (mesh_builder.hpp), and the unit shapes props and the crowd are made of.
navgraph_add_library(NAME sim_mesh
  SOURCES mesh_builder.cpp
  PUBLIC_LINK navgraph::sim_world
  PRIVATE_LINK navgraph::msgs
  INCLUDE_DIRS ${SIM_INCLUDE})
