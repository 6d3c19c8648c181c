#include "io/register.hpp"

#include "navgraph/engine/node_list.hpp"

// The io node types, one line each (navgraph/engine/node_list.hpp).
#define NAVGRAPH_IO_NODES(X)                                  \
  X(CloudSource) /* io.cloud_source: cloud_source_node.cpp */ \
  X(CloudSink)   /* io.cloud_sink: cloud_sink_node.cpp */

namespace navgraph::io {

NAVGRAPH_IO_NODES(NAVGRAPH_DECLARE_NODE)

void RegisterIoNodes(engine::Registry& registry) { NAVGRAPH_IO_NODES(NAVGRAPH_REGISTER_NODE) }

}  // namespace navgraph::io
