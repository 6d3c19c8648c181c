#pragma once

namespace navgraph::engine {
class Registry;
}

namespace navgraph::io {

// Registers io.* node types (point cloud files in and out): each of the functions below
// (register.cpp).
void RegisterIoNodes(engine::Registry& registry);

// One per node type, each defined in the adapter file named after the kind.
void RegisterCloudSourceNode(engine::Registry& registry);  // io.cloud_source
void RegisterCloudSinkNode(engine::Registry& registry);    // io.cloud_sink

}  // namespace navgraph::io
