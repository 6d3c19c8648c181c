# The mapping verbs (navgraph eval, merge, optimize; mapping/tools/) and two programs: the
# truth-posed map of a simulated log (docs/mapping-eval.md, "Example") and the mapper
# alone on a simulated log (docs/mapping.md). Programs land in build/tools/.
navgraph_add_library(NAME mapping_tools
  SOURCES mapping/tools/eval_command.cpp mapping/tools/merge_command.cpp
    mapping/tools/optimize_command.cpp mapping/tools/register_commands.cpp
  PUBLIC_LINK navgraph::cli
  PRIVATE_LINK navgraph::mapping_eval navgraph::mapping_render navgraph::mapping_merge
    navgraph::mapping_pose_graph navgraph::io_tum navgraph::sim_core CLI11::CLI11
    nlohmann_json::nlohmann_json)

add_executable(mapping_truth_map mapping/tools/truth_map.cpp)
target_link_libraries(mapping_truth_map PRIVATE navgraph::perception_dataset navgraph::io_tum
  navgraph::io CLI11::CLI11)
add_executable(mapping_mapper_replay mapping/tools/mapper_replay.cpp)
target_link_libraries(mapping_mapper_replay PRIVATE navgraph::mapping_slam navgraph::io_tum
  navgraph::mapping_eval navgraph::perception_dataset CLI11::CLI11)
foreach(tool mapping_truth_map mapping_mapper_replay)
  navgraph_set_target_properties(${tool})
  set_target_properties(${tool} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)
endforeach()
