# navgraph::msgs — the message types, header-only, no dependencies: algorithms use it.
# Its own include root, so that an algorithm library (which links msgs, not engine)
# cannot include an engine header.
add_library(navgraph_msgs INTERFACE)
add_library(navgraph::msgs ALIAS navgraph_msgs)
set_target_properties(navgraph_msgs PROPERTIES EXPORT_NAME msgs)
target_include_directories(navgraph_msgs INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/msgs/include> $<INSTALL_INTERFACE:include>)
target_compile_features(navgraph_msgs INTERFACE cxx_std_20)
install(TARGETS navgraph_msgs EXPORT navgraphTargets)

# The helpers every layer shares (violations, atomic writes, angles, random numbers, ...).
add_subdirectory(base)

# navgraph::engine — the runtime. No algorithm code here.
navgraph_add_library(NAME engine
  SOURCES
    src/params.cpp
    src/registry.cpp
    src/loader.cpp
    src/joiner.cpp
    src/runtime.cpp
    src/stats.cpp
  PUBLIC_LINK navgraph::msgs
  PRIVATE_LINK TBB::tbb yaml-cpp
  INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/include)

# Logs: MCAP reader/writer (navgraph::mcap, no engine dependency) and record/replay on
# top of it (navgraph::log).
add_subdirectory(log)

# The command line without any domain (run, record, validate, nodes, graph, info).
add_subdirectory(cli)
