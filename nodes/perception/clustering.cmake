# Euclidean clustering and the cluster split of paper Sec. 4.1 (docs/perception-clustering.md).
navgraph_add_algorithm(NAME perception_clustering
  SOURCES perception/euclidean_clustering.cpp perception/cluster_split.cpp
  PUBLIC_LINK navgraph::msgs Eigen3::Eigen
  INCLUDE_DIRS ${NODES_INCLUDE}
  TESTS perception/euclidean_clustering_test.cpp perception/cluster_split_test.cpp
  TEST_LIBS navgraph::perception navgraph::io pcl_segmentation pcl_kdtree pcl_search pcl_common)
