# Merging the partial maps of several runs (paper Sec. 2.3, 6.2; `navgraph merge`,
# docs/mapping-merge.md): FPFH + 4-DOF RANSAC for the coarse alignment (PCL's features,
# kept inside global_registration.cpp), ICP refinement, inter-run edges, one pose graph.
find_package(PCL 1.12 REQUIRED COMPONENTS features)
navgraph_add_algorithm(NAME mapping_merge
  SOURCES mapping/global_registration.cpp mapping/merge.cpp
  PUBLIC_LINK navgraph::mapping_slam Eigen3::Eigen
  PRIVATE_LINK pcl_features pcl_search pcl_kdtree pcl_common nanoflann::nanoflann
  INCLUDE_DIRS ${NODES_INCLUDE}
  TESTS mapping/global_registration_test.cpp)
target_include_directories(navgraph_mapping_merge SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
