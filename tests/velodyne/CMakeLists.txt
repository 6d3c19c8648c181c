# Tests of velodyne; navgraph_add_test and navgraph_add_fuzzer come from tests/CMakeLists.txt.
