# drivers/velodyne — HDL-32E packets -> points -> revolutions, and its node adapters;
# see drivers/README.md. tinyxml2 and yaml-cpp are private (calibration files only).
navgraph_add_domain(velodyne REGISTER register.cpp INCLUDE_DIRS ${DRIVERS_INCLUDE})
navgraph_add_algorithm(NAME velodyne
  SOURCES calibration.cpp hdl32e.cpp hdl32e_encoder.cpp
  PUBLIC_LINK navgraph::msgs
  PRIVATE_LINK tinyxml2 yaml-cpp
  INCLUDE_DIRS ${DRIVERS_INCLUDE}
  DOMAIN velodyne
  ADAPTERS pcap_source_node.cpp udp_source_node.cpp decoder_node.cpp pcap_sink_node.cpp
  ADAPTER_LINK navgraph::net)
