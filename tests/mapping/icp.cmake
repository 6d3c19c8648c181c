# ICP (nodes/mapping/icp.cmake): synthetic scenes with known answers, failure results, the
# information matrix, the real HDL-32E pair; and a simulated pair of HDL-32E scans.
navgraph_add_test(mapping_icp_test icp_test.cpp LIBS navgraph::mapping_icp navgraph::io)
navgraph_add_test(mapping_icp_sim_test icp_sim_test.cpp
  LIBS navgraph::mapping_icp navgraph::sim_core navgraph::sim_mesh navgraph::velodyne)
