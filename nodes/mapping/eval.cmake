# Scoring a mapping run against the simulator's ground truth (mapping/eval/,
# docs/mapping-eval.md, `navgraph eval`): ATE/RPE, map-to-surface distances (Embree point
# queries), pedestrian points left in the map, and the top-down map picture.
#
find_package(embree 3 REQUIRED CONFIG)
find_package(TBB REQUIRED)
navgraph_add_algorithm(NAME mapping_eval
  SOURCES mapping/eval/eval_stats.cpp mapping/eval/trajectory_eval.cpp
    mapping/eval/surface_distance.cpp mapping/eval/dynamic_points.cpp mapping/eval/map_cloud.cpp
  PUBLIC_LINK navgraph::io_tum Eigen3::Eigen
  PRIVATE_LINK embree TBB::tbb navgraph::io navgraph::msgs pcl_io pcl_common
  INCLUDE_DIRS ${NODES_INCLUDE}
  TESTS mapping/trajectory_eval_test.cpp mapping/surface_distance_test.cpp
    mapping/dynamic_points_test.cpp TEST_LIBS navgraph::msgs)
target_include_directories(navgraph_mapping_eval SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# The top-down map picture, apart so that the map builder links it without Embree.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
navgraph_add_algorithm(NAME mapping_render
  SOURCES mapping/map_render.cpp
  PUBLIC_LINK navgraph::io_tum Eigen3::Eigen
  PRIVATE_LINK opencv_core opencv_imgproc opencv_imgcodecs
  INCLUDE_DIRS ${NODES_INCLUDE}
  TESTS mapping/map_io_render_test.cpp
  TEST_LIBS navgraph::mapping_eval navgraph::io opencv_core opencv_imgcodecs)
target_include_directories(navgraph_mapping_render SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
