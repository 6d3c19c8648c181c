# Keyframes, loop-closure candidates and the mapper that joins ICP, the pose graph and the
# map builder (paper Sec. 5); docs/mapping.md.
navgraph_add_algorithm(NAME mapping_slam
  SOURCES mapping/keyframes.cpp mapping/mapper.cpp
  PUBLIC_LINK navgraph::mapping_icp navgraph::mapping_pose_graph navgraph::mapping_map
    Eigen3::Eigen
  INCLUDE_DIRS ${NODES_INCLUDE}
  DOMAIN mapping ADAPTERS mapping/mapper_node.cpp
  ADAPTER_LINK navgraph::mapping_render navgraph::io_tum nlohmann_json::nlohmann_json
  TESTS mapping/keyframes_test.cpp mapping/mapper_test.cpp)
