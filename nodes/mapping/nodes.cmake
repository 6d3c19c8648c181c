# The mapping node adapters (the only mapping files that link the engine).
navgraph_add_library(NAME mapping_nodes
  SOURCES mapping/register.cpp mapping/mapper_node.cpp
  PUBLIC_LINK navgraph::engine
  PRIVATE_LINK navgraph::mapping_slam navgraph::mapping_render navgraph::io_tum
    nlohmann_json::nlohmann_json
  INCLUDE_DIRS ${NODES_INCLUDE})
