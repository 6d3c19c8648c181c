# navgraph::cli — the command line without any domain: the command registry, the one
# parse, the stop signals, and the engine's own verbs (run, record, validate, nodes,
# graph, info). Each domain adds its verbs through its registration; the navgraph binary
# is the composition root's (nodes/main.cpp).
navgraph_add_library(NAME cli
  SOURCES src/cli.cpp src/engine_commands.cpp
  PUBLIC_LINK navgraph::engine
  PRIVATE_LINK navgraph::log CLI11::CLI11
  INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(navgraph_cli PRIVATE NAVGRAPH_VERSION="${PROJECT_VERSION}")
