# drivers/sim/osm — the world from OpenStreetMap (osm_world.hpp): the digital map's reader
# (nodes/digital_map/osm_file.hpp) and local frame, the tags read as a world.
navgraph_add_library(NAME sim_osm
  SOURCES osm_world.cpp
  PUBLIC_LINK navgraph::sim_world navgraph::digital_map
  INCLUDE_DIRS ${SIM_INCLUDE})
