find_package(benchmark REQUIRED)

# Engine overhead per hop, next to a raw tbb::flow graph.
add_executable(engine_bench engine_bench.cpp)
target_link_libraries(engine_bench PRIVATE navgraph::engine TBB::tbb benchmark::benchmark)
navgraph_set_target_properties(engine_bench)

# Min-max ground removal per KITTI scan, next to PCL's RANSAC plane segmentation.
add_executable(ground_removal_bench ground_removal_bench.cpp)
target_link_libraries(ground_removal_bench PRIVATE navgraph::perception navgraph::io
  pcl_segmentation pcl_sample_consensus pcl_common benchmark::benchmark)
target_include_directories(ground_removal_bench PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(ground_removal_bench PRIVATE NAVGRAPH_DATA_DIR="${NAVGRAPH_DATA_DIR}")
navgraph_set_target_properties(ground_removal_bench)

# MCAP write/read throughput per compression on HDL-32E packets and KITTI-sized clouds.
add_executable(mcap_bench mcap_bench.cpp)
target_link_libraries(mcap_bench PRIVATE navgraph::mcap benchmark::benchmark)
target_compile_definitions(mcap_bench PRIVATE NAVGRAPH_DATA_DIR="${NAVGRAPH_DATA_DIR}")
navgraph_set_target_properties(mcap_bench)

# HDL-32E driver: decode + revolution assembly and the pcap reader on the real capture.
add_executable(velodyne_bench velodyne_bench.cpp)
target_link_libraries(velodyne_bench PRIVATE navgraph::velodyne navgraph::net benchmark::benchmark)
target_compile_definitions(velodyne_bench PRIVATE NAVGRAPH_DATA_DIR="${NAVGRAPH_DATA_DIR}")
navgraph_set_target_properties(velodyne_bench)

# The simulator's real-time factor: the HDL-32E alone, with the crowd, with every sensor.
add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE navgraph::sim_core benchmark::benchmark)
target_compile_definitions(sim_bench PRIVATE NAVGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
navgraph_set_target_properties(sim_bench)

# Perception benches, one file per part (bench/perception_*.cmake).
include(perception_clustering.cmake)
include(perception_features.cmake)
include(perception_classifier.cmake)
include(perception_obstacle_grid.cmake)
include(perception_pipeline.cmake)

# Mapping benches, one file per part (bench/mapping_*.cmake).
include(mapping_pose_graph.cmake)
include(mapping_icp.cmake)
include(mapping_eval.cmake)

# Localization on the digital map (docs/localization.md): the wall matcher next to OpenCV's
# matchTemplate and the Gaussian-map azimuth, on Monaco's buildings.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_executable(localization_bench localization_bench.cpp)
target_link_libraries(localization_bench PRIVATE navgraph::localization_map navgraph::digital_map
  opencv_core opencv_imgproc)
target_include_directories(localization_bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(localization_bench PRIVATE NAVGRAPH_DATA_DIR="${NAVGRAPH_DATA_DIR}")
navgraph_set_target_properties(localization_bench)
