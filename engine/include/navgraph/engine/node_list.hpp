#pragma once

// A domain's list of node types, written once in its register.cpp, one line per type:
//
//   #define NAVGRAPH_MAPPING_NODES(X) X(Mapper) X(...)   (one X(Kind) per line)
//
//   NAVGRAPH_MAPPING_NODES(NAVGRAPH_DECLARE_NODE)
//   void RegisterMappingNodes(engine::Registry& registry) {
//     NAVGRAPH_MAPPING_NODES(NAVGRAPH_REGISTER_NODE)
//   }
//
// X(Kind) stands for `void Register<Kind>Node(engine::Registry&)`, defined in the node's
// adapter file (<kind>_node.cpp) in the same namespace. Adding a node type adds one line.

namespace navgraph::engine {
class Registry;
}

#define NAVGRAPH_DECLARE_NODE(Kind) \
  void Register##Kind##Node(::navgraph::engine::Registry& registry);
#define NAVGRAPH_REGISTER_NODE(Kind) Register##Kind##Node(registry);
