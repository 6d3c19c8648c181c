# drivers/net — capture files and UDP sockets; see drivers/README.md. libpcap is
# private: its headers stay in pcap_file.cpp.
navgraph_add_library(NAME net
  SOURCES pcap_file.cpp udp_socket.cpp
  PRIVATE_LINK pcap
  INCLUDE_DIRS ${DRIVERS_INCLUDE})
