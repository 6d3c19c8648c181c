# drivers/nmea — NMEA 0183 GNSS sentences -> msgs::GnssFix (library), and the
# gnss.* source nodes (adapter). See drivers/README.md.
navgraph_add_domain(nmea REGISTER register.cpp LINK navgraph::nmea navgraph::stream)
navgraph_add_algorithm(NAME nmea
  SOURCES sentence.cpp decoder.cpp
  PUBLIC_LINK navgraph::msgs navgraph::stream
  INCLUDE_DIRS ${DRIVERS_INCLUDE}
  DOMAIN nmea ADAPTERS nmea_source_node.cpp)
