# Paper Sec. 5.2: ICP between keyframes (odometry as the initial guess) and for loop
# closure — point-to-plane / point-to-point with a robust kernel, voxel downsampling,
# PCA normals, nanoflann KD-tree (header-only, private to icp.cpp). docs/mapping-icp.md.
find_package(nanoflann REQUIRED)
navgraph_add_algorithm(NAME mapping_icp
  SOURCES mapping/icp.cpp mapping/voxel_grid.cpp
  PUBLIC_LINK navgraph::msgs Eigen3::Eigen
  PRIVATE_LINK nanoflann::nanoflann
  INCLUDE_DIRS ${NODES_INCLUDE}
  TESTS mapping/icp_test.cpp mapping/icp_sim_test.cpp
  TEST_LIBS navgraph::io navgraph::sim_core navgraph::sim_mesh navgraph::velodyne)
