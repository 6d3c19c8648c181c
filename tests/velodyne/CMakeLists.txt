# Tests of the HDL-32E driver (drivers/net, drivers/velodyne); navgraph_add_test and
# navgraph_add_fuzzer come from tests/CMakeLists.txt. They read the real capture from
# NAVGRAPH_DATA_DIR/hdl32e.
set(VELODYNE_TEST_DIR ${CMAKE_CURRENT_SOURCE_DIR})

navgraph_add_test(velodyne_pcap_test pcap_test.cpp LIBS navgraph::net)
navgraph_add_test(velodyne_calibration_test calibration_test.cpp LIBS navgraph::velodyne navgraph::net)
navgraph_add_test(velodyne_hdl32e_test hdl32e_test.cpp
  LIBS navgraph::velodyne navgraph::net Eigen3::Eigen)
navgraph_add_test(velodyne_nodes_test velodyne_nodes_test.cpp
  LIBS navgraph::velodyne_nodes navgraph::velodyne navgraph::net navgraph::engine)
navgraph_add_test(velodyne_encoder_test encoder_test.cpp LIBS navgraph::velodyne navgraph::net)
foreach(t velodyne_pcap_test velodyne_calibration_test velodyne_hdl32e_test velodyne_nodes_test)
  target_include_directories(${t} PRIVATE ${VELODYNE_TEST_DIR})
endforeach()

navgraph_add_fuzzer(hdl32e_packet_fuzz hdl32e_packet_fuzz.cpp LIBS navgraph::velodyne)
navgraph_add_fuzzer(pcap_reader_fuzz pcap_reader_fuzz.cpp LIBS navgraph::net)
