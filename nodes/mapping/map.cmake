# The voxel map and the map builder (paper Sec. 2.3, 5); docs/mapping-map.md.
navgraph_add_algorithm(NAME mapping_map
  SOURCES mapping/voxel_map.cpp mapping/map_builder.cpp mapping/keyframe_io.cpp
  PUBLIC_LINK navgraph::msgs Eigen3::Eigen
  PRIVATE_LINK navgraph::io
  INCLUDE_DIRS ${NODES_INCLUDE}
  TESTS mapping/map_builder_test.cpp mapping/keyframe_io_test.cpp TEST_LIBS navgraph::io)
