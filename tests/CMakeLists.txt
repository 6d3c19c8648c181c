find_package(GTest REQUIRED)
include(GoogleTest)

add_library(navgraph_test_support STATIC support/test_nodes.cpp)
target_link_libraries(navgraph_test_support PUBLIC navgraph::engine)
target_include_directories(navgraph_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
navgraph_set_target_properties(navgraph_test_support)

# navgraph_add_test(<name> <source> LIBS ...): one executable per file, discovered by ctest.
function(navgraph_add_test name source)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE GTest::gtest_main GTest::gmock ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE
    NAVGRAPH_DATA_DIR="${NAVGRAPH_DATA_DIR}"
    NAVGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    NAVGRAPH_BINARY="$<TARGET_FILE:navgraph>")
  navgraph_set_target_properties(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

# navgraph_add_fuzzer(<name> <source> LIBS ...): a libFuzzer target, built only with
# -DNAVGRAPH_FUZZ=ON and clang (scripts/fuzz.sh); the source defines
# LLVMFuzzerTestOneInput. Without NAVGRAPH_FUZZ the same source is built as a
# regression test that replays the files of tests/fuzz/corpus/<name>/ once each.
function(navgraph_add_fuzzer name source)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  navgraph_set_target_properties(${name})
  if(NAVGRAPH_FUZZ)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/fuzz/replay_main.cpp)
    add_test(NAME ${name}_corpus
             COMMAND ${name} ${CMAKE_SOURCE_DIR}/tests/fuzz/corpus/${name})
  endif()
endfunction()

# The tests declared beside their algorithm (navgraph_add_algorithm ... TESTS, in
# cmake/NavgraphHelpers.cmake): built here, before the files below add to them.
get_property(declared_tests GLOBAL PROPERTY NAVGRAPH_DECLARED_TESTS)
foreach(name IN LISTS declared_tests)
  get_property(source GLOBAL PROPERTY NAVGRAPH_TEST_${name}_SOURCE)
  get_property(libs GLOBAL PROPERTY NAVGRAPH_TEST_${name}_LIBS)
  navgraph_add_test(${name} ${source} LIBS ${libs})
endforeach()

navgraph_add_test(loader_test loader_test.cpp LIBS navgraph_test_support)
navgraph_add_test(runtime_test runtime_test.cpp LIBS navgraph_test_support nlohmann_json::nlohmann_json)
target_include_directories(cloud_io_test PRIVATE ${PCL_INCLUDE_DIRS})
navgraph_add_test(graphs_test graphs_test.cpp LIBS navgraph::nodes)
navgraph_add_test(cli_test cli_test.cpp LIBS navgraph::io nlohmann_json::nlohmann_json)
add_dependencies(cli_test navgraph)
navgraph_add_test(record_replay_test record_replay_test.cpp LIBS navgraph::log navgraph_test_support)
navgraph_add_test(run_log_js_test run_log_js_test.cpp LIBS navgraph::mcap nlohmann_json::nlohmann_json)
add_dependencies(run_log_js_test navgraph)
navgraph_add_test(live_test live_test.cpp LIBS navgraph::log navgraph::net navgraph::nmea)
add_dependencies(live_test navgraph)
navgraph_add_test(codec_test codec_test.cpp LIBS navgraph::log nlohmann_json::nlohmann_json)
# localization.localizer through the binary: the graph, bad map files.
navgraph_add_test(localization_node_test localization/localizer_node_test.cpp
  LIBS navgraph_test_support)
add_dependencies(localization_node_test navgraph)

add_subdirectory(velodyne)
add_subdirectory(sensors)
add_subdirectory(log)
add_subdirectory(sim)
add_subdirectory(perception)
add_subdirectory(mapping)
add_subdirectory(fuzz)

# The layers of docs/architecture.md: no file includes across a forbidden layer.
include(layers.cmake)

# find_package(navgraph) works for a project outside this tree.
add_test(NAME downstream_find_package
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/downstream/run.sh ${PROJECT_BINARY_DIR} ${NAVGRAPH_DATA_DIR})
set_tests_properties(downstream_find_package PROPERTIES TIMEOUT 600)

# The code follows .clang-format (Google style, 100 columns).
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  file(GLOB_RECURSE NAVGRAPH_FORMATTED CONFIGURE_DEPENDS
    ${PROJECT_SOURCE_DIR}/engine/*.cpp ${PROJECT_SOURCE_DIR}/engine/*.hpp
    ${PROJECT_SOURCE_DIR}/nodes/*.cpp ${PROJECT_SOURCE_DIR}/nodes/*.hpp
    ${PROJECT_SOURCE_DIR}/drivers/*.cpp ${PROJECT_SOURCE_DIR}/drivers/*.hpp
    ${PROJECT_SOURCE_DIR}/tests/*.cpp ${PROJECT_SOURCE_DIR}/tests/*.hpp
    ${PROJECT_SOURCE_DIR}/bench/*.cpp)
  add_test(NAME format_check COMMAND ${CLANG_FORMAT} --dry-run --Werror ${NAVGRAPH_FORMATTED})
endif()
