#pragma once

// A whole input file (a graph, a scenario, a trajectory, a CSV) read into memory, for the
// parsers that report errors by line.

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

namespace navgraph::base {

// The file's bytes, or nullopt when it cannot be opened or read (the caller names it).
inline std::optional<std::string> ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return std::move(text).str();
}

}  // namespace navgraph::base
