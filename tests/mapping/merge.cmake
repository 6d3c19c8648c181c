# `navgraph merge` on the synthetic yard's runs written as mapping.mapper writes them
# (the library's tests are declared with it, nodes/mapping/merge.cmake).
navgraph_add_test(mapping_merge_test merge_test.cpp
  LIBS navgraph::mapping_merge navgraph::io_tum nlohmann_json::nlohmann_json
    navgraph_test_support)
add_dependencies(mapping_merge_test navgraph)
