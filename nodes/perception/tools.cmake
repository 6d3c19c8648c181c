# The perception verb (navgraph train-svm; perception/tools/) and three programs: the
# scores of the perception on held-out simulated scenes, the cluster split's score, and the
# pictures of docs/perception.md. Programs land in build/tools/.
navgraph_add_library(NAME perception_tools
  SOURCES perception/tools/train_svm_command.cpp perception/tools/register_commands.cpp
  PUBLIC_LINK navgraph::cli
  PRIVATE_LINK navgraph::perception_frontend navgraph::perception_dataset
    navgraph::perception_classifier navgraph::perception_training CLI11::CLI11
    nlohmann_json::nlohmann_json)

add_executable(perception_score perception/tools/score.cpp)
target_link_libraries(perception_score PRIVATE navgraph::perception navgraph::perception_dataset
  navgraph::perception_frontend navgraph::perception_classifier navgraph::perception_tracking
  navgraph::perception_grid CLI11::CLI11 nlohmann_json::nlohmann_json)
add_executable(perception_split_score perception/tools/split_score.cpp)
target_link_libraries(perception_split_score PRIVATE navgraph::perception_frontend
  navgraph::perception_dataset CLI11::CLI11)
add_executable(perception_pictures perception/tools/pictures.cpp)
target_link_libraries(perception_pictures PRIVATE navgraph::perception_frontend
  navgraph::perception_classifier navgraph::perception_grid navgraph::perception_render
  navgraph::io navgraph::net navgraph::velodyne)
target_compile_definitions(perception_pictures PRIVATE NAVGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  NAVGRAPH_DATA_DIR="${NAVGRAPH_DATA_DIR}")
foreach(tool perception_score perception_split_score perception_pictures)
  navgraph_set_target_properties(${tool})
  set_target_properties(${tool} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)
endforeach()
