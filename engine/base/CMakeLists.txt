# navgraph::base — the helpers every layer shares (docs/architecture.md): Validate messages,
# files written whole, angles, seeded random numbers, SE(2) poses, an object pool. Depends
# on nothing of navgraph's and nothing outside the standard library; every navgraph library
# links it (navgraph_add_library).
navgraph_add_library(NAME base
  SOURCES src/atomic_file.cpp src/scalar.cpp
  INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/include)

# navgraph::yaml — YAML documents read into plain structs (navgraph/base/yaml_reader.hpp),
# with the scalar grammar of navgraph/base/scalar.hpp. In the base layer; yaml-cpp only.
navgraph_add_library(NAME yaml
  SOURCES src/yaml_reader.cpp
  PUBLIC_LINK yaml-cpp
  INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/include)

navgraph_declare_test(base/scalar_test.cpp LIBS navgraph::base)
navgraph_declare_test(base/yaml_reader_test.cpp LIBS navgraph::yaml Eigen3::Eigen)
navgraph_declare_test(base/text_lines_test.cpp LIBS navgraph::base)
