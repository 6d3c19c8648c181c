# Tests of the run scoring of `navgraph eval` (nodes/mapping/eval.cmake; docs/mapping-eval.md):
# the libraries' tests are declared with them; here what needs more.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
target_include_directories(mapping_map_io_render_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# `navgraph eval` end to end on a tiny synthetic run in the small scenario's world.
navgraph_add_test(mapping_eval_cli_test eval_cli_test.cpp
  LIBS navgraph::mapping_eval navgraph::io navgraph::sim_core nlohmann_json::nlohmann_json
    navgraph_test_support)
add_dependencies(mapping_eval_cli_test navgraph)
