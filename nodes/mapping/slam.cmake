# Keyframes, loop-closure candidates and the mapper that joins ICP, the pose graph and the
# map builder (paper Sec. 5); docs/mapping.md.
navgraph_add_library(NAME mapping_slam
  SOURCES mapping/keyframes.cpp
  PUBLIC_LINK Eigen3::Eigen
  INCLUDE_DIRS ${NODES_INCLUDE})
