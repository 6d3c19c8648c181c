# navgraph::base — the helpers every layer shares (docs/architecture.md): Validate messages,
# files written whole, angles, seeded random numbers, SE(2) poses, an object pool. Depends
# on nothing of navgraph's and nothing outside the standard library; every navgraph library
# links it (navgraph_add_library).
navgraph_add_library(NAME base
  SOURCES src/atomic_file.cpp
  INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/include)
