# drivers/nmea — NMEA 0183 GNSS sentences -> msgs::GnssFix (library), and the
# gnss.* source nodes (adapter). See drivers/README.md.
navgraph_add_library(NAME nmea
  SOURCES sentence.cpp decoder.cpp
  PUBLIC_LINK navgraph::msgs navgraph::stream
  INCLUDE_DIRS ${DRIVERS_INCLUDE})

navgraph_add_library(NAME nmea_nodes
  SOURCES register.cpp nmea_source_node.cpp
  PUBLIC_LINK navgraph::nmea navgraph::stream navgraph::engine)
