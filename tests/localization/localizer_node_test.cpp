// localization.localizer as a user meets it: graphs/localization.yaml validates, and a map
// file that is missing, is not OSM or holds no building stops the run with the node and the
// file named.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/process.hpp"

namespace navgraph {
namespace {

namespace fs = std::filesystem;
const std::string kGraph = std::string(NAVGRAPH_SOURCE_DIR) + "/graphs/localization.yaml";

testing_support::RunResult Navgraph(const std::vector<std::string>& args) {
  return testing_support::Run(NAVGRAPH_BINARY, args,
                              fs::path(::testing::TempDir()) / "navgraph_localizer_node_test");
}

TEST(LocalizerNode, TheGraphValidates) {
  const auto r = Navgraph({"validate", kGraph});
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST(LocalizerNode, BadMapFilesStopTheRunNamingNodeAndFile) {
  const fs::path dir = fs::path(::testing::TempDir()) / "navgraph_localizer_maps";
  fs::create_directories(dir);
  const fs::path streets = dir / "streets.osm";
  std::ofstream(streets) << R"(<osm version="0.6">
  <node id="1" version="1" lat="35.68" lon="139.76"/>
  <node id="2" version="1" lat="35.68" lon="139.77"/>
  <way id="5" version="1"><nd ref="1"/><nd ref="2"/><tag k="highway" v="primary"/></way>
</osm>
)";
  const fs::path garbage = dir / "garbage.osm";
  std::ofstream(garbage) << "not xml <<<";
  struct Case {
    std::string file, message;
  };
  for (const Case& c : {Case{(dir / "none.osm").string(), "' does not exist"},
                        Case{streets.string(), "' holds no building"},
                        Case{garbage.string(), "OSM file '" + garbage.string() + "': "}}) {
    SCOPED_TRACE(c.file);
    const auto r = Navgraph({"run", kGraph, "--out", (dir / "out").string(), "--set",
                             "map=" + c.file, "--duration", "1", "-q"});
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("node 'localizer' (localization.localizer)"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.file), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace navgraph
