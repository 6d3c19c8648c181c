# The mapper (ICP edges, loop closure, pose graph, map) alone on a simulated log, without
# the engine or the perception: its per-keyframe costs and its trajectory against the truth.
add_executable(mapping_mapper_replay mapping_mapper_replay.cpp)
target_link_libraries(mapping_mapper_replay PRIVATE navgraph::mapping_slam navgraph::mapping_tum
  navgraph::mapping_eval navgraph::perception_dataset CLI11::CLI11)
navgraph_set_target_properties(mapping_mapper_replay)
