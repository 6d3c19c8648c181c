# Tests of sensors; navgraph_add_test and navgraph_add_fuzzer come from tests/CMakeLists.txt.
navgraph_add_test(stream_test stream_test.cpp LIBS navgraph::stream)
navgraph_add_test(nmea_test nmea_test.cpp LIBS navgraph::nmea)
navgraph_add_test(odometry_test odometry_test.cpp LIBS navgraph::odometry)
navgraph_add_test(sensor_nodes_test sensor_nodes_test.cpp
  LIBS navgraph::nmea_nodes navgraph::odometry_nodes)

navgraph_add_fuzzer(nmea_decoder_fuzz nmea_decoder_fuzz.cpp LIBS navgraph::nmea navgraph::stream)
navgraph_add_fuzzer(odometry_protocol_fuzz odometry_protocol_fuzz.cpp LIBS navgraph::odometry)
