add_executable(navgraph main.cpp sim_command.cpp train_svm_command.cpp optimize_command.cpp)
target_link_libraries(navgraph PRIVATE navgraph::engine navgraph::log navgraph::nodes navgraph::sim_core CLI11::CLI11
  navgraph::perception_frontend navgraph::perception_dataset navgraph::perception_classifier
  navgraph::mapping_pose_graph nlohmann_json::nlohmann_json)
# navgraph eval (docs/mapping-eval.md)
target_sources(navgraph PRIVATE eval_command.cpp)
target_link_libraries(navgraph PRIVATE navgraph::mapping_eval navgraph::mapping_render)
# navgraph merge (docs/mapping-merge.md)
target_sources(navgraph PRIVATE merge_command.cpp)
target_link_libraries(navgraph PRIVATE navgraph::mapping_merge navgraph::mapping_tum)
target_compile_definitions(navgraph PRIVATE NAVGRAPH_VERSION="${PROJECT_VERSION}")
navgraph_set_target_properties(navgraph)
# The binary sits at the top of the build tree: build/navgraph.
set_target_properties(navgraph PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS navgraph RUNTIME DESTINATION bin)
