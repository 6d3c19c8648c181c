#pragma once

namespace navgraph::engine {
class Registry;
}

namespace navgraph::io {

// Registers io.* node types (point cloud files in and out)
// (the list in register.cpp; a live kind and its replay twin *_file_source are one type).
void RegisterIoNodes(engine::Registry& registry);

}  // namespace navgraph::io
