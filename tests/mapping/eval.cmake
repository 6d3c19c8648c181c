# Tests of the run scoring of `navgraph eval` (nodes/mapping/eval.cmake; docs/mapping-eval.md).
navgraph_add_test(mapping_tum_test tum_test.cpp LIBS navgraph::io_tum)
navgraph_add_test(mapping_trajectory_eval_test trajectory_eval_test.cpp LIBS navgraph::mapping_eval)
navgraph_add_test(mapping_surface_distance_test surface_distance_test.cpp
  LIBS navgraph::mapping_eval navgraph::msgs)
navgraph_add_test(mapping_dynamic_points_test dynamic_points_test.cpp LIBS navgraph::mapping_eval)
# OpenCV only to read the picture back.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
navgraph_add_test(mapping_map_io_render_test map_io_render_test.cpp
  LIBS navgraph::mapping_eval navgraph::mapping_render navgraph::io opencv_core opencv_imgcodecs)
target_include_directories(mapping_map_io_render_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# `navgraph eval` end to end on a tiny synthetic run in the small scenario's world.
navgraph_add_test(mapping_eval_cli_test eval_cli_test.cpp
  LIBS navgraph::mapping_eval navgraph::io navgraph::sim_core nlohmann_json::nlohmann_json
    navgraph_test_support)
add_dependencies(mapping_eval_cli_test navgraph)
