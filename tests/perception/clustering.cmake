# Euclidean clustering (against pcl::EuclideanClusterExtraction) and the cluster split:
# declared with the library (nodes/perception/clustering.cmake).
target_include_directories(perception_euclidean_clustering_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
