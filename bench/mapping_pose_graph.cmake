# The pose-graph optimiser (Sec. 5.1) on the standard benchmarks, head to head with Ceres
# (the same g2o residual, SPARSE_NORMAL_CHOLESKY + SuiteSparse, one thread). Ceres only
# here: never linked into the libraries. Run with OPENBLAS_NUM_THREADS=1.
find_package(Ceres REQUIRED)
add_executable(mapping_pose_graph_bench mapping_pose_graph_bench.cpp)
target_link_libraries(mapping_pose_graph_bench PRIVATE navgraph::mapping_pose_graph Ceres::ceres)
target_compile_definitions(mapping_pose_graph_bench PRIVATE NAVGRAPH_DATA_DIR="${NAVGRAPH_DATA_DIR}")
navgraph_set_target_properties(mapping_pose_graph_bench)
