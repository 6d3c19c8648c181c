# navgraph::mcap — MCAP writer and reader (https://mcap.dev/spec). No engine
# dependency: usable alone. zstd and lz4 stay private (plain library names so that the
# exported package needs no find module for them).
navgraph_add_library(NAME mcap
  SOURCES
    src/mcap_writer.cpp
    src/mcap_reader.cpp
    src/mcap_format.cpp
  PRIVATE_LINK zstd lz4
  INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/include)

# navgraph::log — record and replay on the engine: message codecs (Foxglove schemas),
# the recorder (port taps -> MCAP) and the player (MCAP -> source nodes).
navgraph_add_library(NAME log
  SOURCES
    src/codec.cpp
    src/recorder.cpp
    src/player.cpp
  PUBLIC_LINK navgraph::mcap navgraph::engine
  PRIVATE_LINK nlohmann_json::nlohmann_json)
