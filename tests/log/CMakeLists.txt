# Tests of log; navgraph_add_test and navgraph_add_fuzzer come from tests/CMakeLists.txt.

# The MCAP writer and reader. The tests also use the library's internal CRC-32 (to forge
# a valid summary around an inserted record), hence the private source directory.
navgraph_add_test(mcap_test mcap_test.cpp LIBS navgraph::mcap)
target_include_directories(mcap_test PRIVATE ${PROJECT_SOURCE_DIR}/engine/log/src)
