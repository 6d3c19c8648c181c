# Tests of log; navgraph_add_test and navgraph_add_fuzzer come from tests/CMakeLists.txt.

# The MCAP writer and reader. The tests also use the library's internal CRC-32 (to forge
# a valid summary around an inserted record), hence the private source directory.
navgraph_add_test(mcap_test mcap_test.cpp LIBS navgraph::mcap)
target_include_directories(mcap_test PRIVATE ${PROJECT_SOURCE_DIR}/engine/log/src)

# Our files read by the reference TypeScript reader @mcap/core (tests/log/js, installed
# by scripts/setup.sh). One ctest, mcap_js_check, that fails when node or the packages
# are missing.
add_executable(mcap_js_check mcap_js_check.cpp)
target_link_libraries(mcap_js_check PRIVATE GTest::gtest_main GTest::gmock navgraph::mcap
  nlohmann_json::nlohmann_json)
target_compile_definitions(mcap_js_check PRIVATE NAVGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
navgraph_set_target_properties(mcap_js_check)
add_test(NAME mcap_js_check COMMAND mcap_js_check)
set_tests_properties(mcap_js_check PROPERTIES TIMEOUT 300)

# The MCAP reader on arbitrary bytes; seeds in tests/fuzz/corpus/mcap_reader_fuzz/.
navgraph_add_fuzzer(mcap_reader_fuzz mcap_reader_fuzz.cpp LIBS navgraph::mcap)
