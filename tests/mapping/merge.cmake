# Merging partial maps (nodes/mapping/merge.cmake): the library on the synthetic yard, and
# `navgraph merge` on the same runs written as mapping.mapper writes them.
navgraph_add_test(mapping_merge_test merge_test.cpp
  LIBS navgraph::mapping_merge navgraph::io_tum nlohmann_json::nlohmann_json
    navgraph_test_support)
add_dependencies(mapping_merge_test navgraph)
navgraph_add_test(mapping_global_registration_test global_registration_test.cpp
  LIBS navgraph::mapping_merge)
