# navgraph eval (docs/mapping-eval.md): the closest-point queries' and the pedestrian
# count's speed on the small scenario's world, and the truth-posed map of a simulated log
# (a program, for the doc's example).
add_executable(mapping_eval_bench mapping_eval_bench.cpp)
target_link_libraries(mapping_eval_bench PRIVATE navgraph::mapping_eval navgraph::sim_core
  benchmark::benchmark)
target_compile_definitions(mapping_eval_bench PRIVATE NAVGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
navgraph_set_target_properties(mapping_eval_bench)
