# drivers/velodyne — HDL-32E packets -> points -> revolutions, and its node adapters;
# see drivers/README.md. tinyxml2 and yaml-cpp are private (calibration files only).
navgraph_add_library(NAME velodyne
  SOURCES calibration.cpp hdl32e.cpp hdl32e_encoder.cpp
  PUBLIC_LINK navgraph::msgs
  PRIVATE_LINK tinyxml2 yaml-cpp
  INCLUDE_DIRS ${DRIVERS_INCLUDE})

navgraph_add_library(NAME velodyne_nodes
  SOURCES register.cpp pcap_source_node.cpp udp_source_node.cpp decoder_node.cpp
    pcap_sink_node.cpp
  PUBLIC_LINK navgraph::engine
  PRIVATE_LINK navgraph::velodyne navgraph::net
  INCLUDE_DIRS ${DRIVERS_INCLUDE})
