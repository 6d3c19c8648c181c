// Every validation error of a graph file, with its message and file:line.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "navgraph/engine/graph_spec.hpp"
#include "support/test_nodes.hpp"

namespace navgraph::engine {
namespace {

using ::testing::HasSubstr;

class LoaderTest : public ::testing::Test {
 protected:
  LoaderTest() { testing::RegisterTestNodes(registry_, std::make_shared<testing::Recorder>()); }

  LoadResult Load(const std::string& yaml, LoadOptions options = {}) {
    return LoadGraphString(yaml, "g.yaml", registry_, options, dir_);
  }
  // The one error a graph must produce.
  Diagnostic OnlyError(const std::string& yaml, LoadOptions options = {}) {
    LoadResult r = Load(yaml, options);
    EXPECT_EQ(r.errors.size(), 1u) << Dump(r);
    return r.errors.empty() ? Diagnostic{} : r.errors.front();
  }
  static std::string Dump(const LoadResult& r) {
    std::string s;
    for (const auto& d : r.errors) s += d.ToString() + "\n";
    return s;
  }
  void Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }

  Registry registry_;
  std::filesystem::path dir_ = std::filesystem::path(::testing::TempDir()) / "navgraph_loader_test";
  void SetUp() override { std::filesystem::create_directories(dir_); }
};

constexpr const char* kValid = R"(
nodes:
  src:
    type: test.source
    params: {count: 3}
  sink:
    type: test.sink
edges:
  - src.out -> sink.in
)";

TEST_F(LoaderTest, ValidGraphLoads) {
  LoadResult r = Load(kValid);
  ASSERT_TRUE(r.ok()) << Dump(r);
  ASSERT_EQ(r.graph.nodes.size(), 2u);
  EXPECT_EQ(r.graph.nodes[0].params.GetInt("count"), 3);
  EXPECT_DOUBLE_EQ(r.graph.nodes[0].params.GetDouble("rate_hz"), 10.0);  // default filled in
  ASSERT_EQ(r.graph.edges.size(), 1u);
  EXPECT_EQ(r.graph.edges[0].ToString(), "src.out -> sink.in");
}

TEST_F(LoaderTest, UnknownNodeTypeSuggestsTheClosest) {
  const Diagnostic d = OnlyError(R"(
nodes:
  src:
    type: test.sorce
)");
  EXPECT_THAT(d.message, HasSubstr("unknown node type 'test.sorce'"));
  EXPECT_THAT(d.message, HasSubstr("did you mean 'test.source'"));
  EXPECT_EQ(d.path, "nodes.src.type");
  EXPECT_EQ(d.where.file, "g.yaml");
  EXPECT_EQ(d.where.line, 4);
  EXPECT_THAT(d.ToString(), HasSubstr("g.yaml:4:11: error: nodes.src.type: unknown node type"));
}

TEST_F(LoaderTest, UnknownTypeWithoutCloseMatchListsKnownTypes) {
  const Diagnostic d = OnlyError("nodes:\n  a:\n    type: zzzzzzzzzzzz\n");
  EXPECT_THAT(d.message, HasSubstr("known types: "));
  EXPECT_THAT(d.message, HasSubstr("test.source"));
}

TEST_F(LoaderTest, UnknownParameterKeyIsAnError) {
  const Diagnostic d = OnlyError(R"(
nodes:
  src:
    type: test.source
    params:
      cuont: 3
  sink: {type: test.sink}
edges: [src.out -> sink.in]
)");
  EXPECT_THAT(d.message, HasSubstr("unknown parameter 'cuont' of test.source"));
  EXPECT_THAT(d.message, HasSubstr("did you mean 'count'"));
  EXPECT_EQ(d.path, "nodes.src.params.cuont");
  EXPECT_EQ(d.where.line, 6);
}

TEST_F(LoaderTest, UnknownNodeFieldIsAnError) {
  const Diagnostic d = OnlyError(R"(
nodes:
  src: {type: test.source, parms: {count: 1}}
  sink: {type: test.sink}
edges: [src.out -> sink.in]
)");
  EXPECT_THAT(d.message, HasSubstr("unknown key 'parms'"));
  EXPECT_THAT(d.message, HasSubstr("did you mean 'params'"));
}

TEST_F(LoaderTest, WrongValueTypes) {
  LoadResult r = Load(R"(
nodes:
  src:
    type: test.source
    params:
      count: abc
      rate_hz: [1, 2]
      points: 2.5
  sink: {type: test.sink}
edges: [src.out -> sink.in]
)");
  ASSERT_EQ(r.errors.size(), 3u) << Dump(r);
  EXPECT_THAT(r.errors[0].message, HasSubstr("expected an integer, got 'abc'"));
  EXPECT_EQ(r.errors[0].where.line, 6);
  EXPECT_THAT(r.errors[1].message, HasSubstr("expected a double, got a sequence"));
  EXPECT_THAT(r.errors[2].message, HasSubstr("expected an integer, got '2.5'"));
}

TEST_F(LoaderTest, OutOfRangeValue) {
  const Diagnostic d = OnlyError(R"(
nodes:
  src: {type: test.source, params: {count: -5}}
  sink: {type: test.sink}
edges: [src.out -> sink.in]
)");
  EXPECT_THAT(d.message, HasSubstr("value -5 is out of range [0, 2147483647]"));
  EXPECT_EQ(d.path, "nodes.src.params.count");
}

TEST_F(LoaderTest, PortTypeMismatch) {
  const Diagnostic d = OnlyError(R"(
nodes:
  imu: {type: test.imu_source}
  sink: {type: test.sink}
  src: {type: test.source}
edges:
  - imu.out -> sink.in
  - src.out -> sink.in
)");
  EXPECT_THAT(d.message,
              HasSubstr("port type mismatch: imu.out sends Imu but sink.in takes PointCloud"));
  EXPECT_EQ(d.where.line, 7);
}

TEST_F(LoaderTest, UnknownPortsAndNodes) {
  LoadResult r = Load(R"(
nodes:
  src: {type: test.source}
  sink: {type: test.sink}
edges:
  - src.outt -> sink.in
  - src.out -> sink.inn
  - src.out -> snk.in
  - src.out -> sink.in
  - not an edge
)");
  ASSERT_EQ(r.errors.size(), 4u) << Dump(r);
  EXPECT_THAT(r.errors[0].message, HasSubstr("has no output port 'outt' (did you mean 'out'?)"));
  EXPECT_THAT(r.errors[1].message, HasSubstr("has no input port 'inn' (did you mean 'in'?)"));
  EXPECT_THAT(r.errors[2].message, HasSubstr("unknown node 'snk' (did you mean 'sink'"));
  EXPECT_THAT(r.errors[3].message, HasSubstr("malformed edge 'not an edge'"));
  EXPECT_EQ(r.errors[3].where.line, 10);
}

TEST_F(LoaderTest, UnconnectedRequiredInput) {
  const Diagnostic d = OnlyError(R"(
nodes:
  src: {type: test.source}
  sink: {type: test.sink}
  lonely: {type: test.sink}
edges: [src.out -> sink.in]
)");
  EXPECT_THAT(d.message, HasSubstr("required input 'in' <PointCloud> is not connected"));
  EXPECT_EQ(d.path, "nodes.lonely");
  EXPECT_EQ(d.where.line, 5);
}

TEST_F(LoaderTest, DuplicateNodeNameInOneFile) {
  LoadResult r = Load(R"(
nodes:
  src: {type: test.source}
  sink: {type: test.sink}
  sink: {type: test.sink}
edges: [src.out -> sink.in]
)");
  ASSERT_FALSE(r.ok());
  bool found = false;
  for (const auto& d : r.errors) found = found || d.message.find("duplicate") != std::string::npos;
  EXPECT_TRUE(found) << Dump(r);
}

TEST_F(LoaderTest, DuplicateNodeNameAcrossAnInclude) {
  Write("part.yaml", "nodes:\n  src: {type: test.source}\n");
  LoadResult r = Load(R"(
include: [part.yaml]
nodes:
  src: {type: test.source}
  sink: {type: test.sink}
edges: [src.out -> sink.in]
)");
  ASSERT_EQ(r.errors.size(), 1u) << Dump(r);
  EXPECT_THAT(r.errors[0].message, HasSubstr("duplicate node name 'src' (first defined at "));
  EXPECT_THAT(r.errors[0].message, HasSubstr("part.yaml:2"));
}

TEST_F(LoaderTest, CycleIsReportedWithItsPath) {
  const Diagnostic d = OnlyError(R"(
nodes:
  src: {type: test.source}
  a: {type: test.pass}
  b: {type: test.pass}
  sink: {type: test.sink}
edges:
  - src.out -> a.in
  - a.out -> b.in
  - b.out -> a.in
  - b.out -> sink.in
)");
  EXPECT_THAT(d.message, HasSubstr("cycle in the graph: a -> b -> a"));
}

TEST_F(LoaderTest, MissingIncludeFile) {
  const Diagnostic d = OnlyError(R"(
include:
  - file: nowhere.yaml
nodes:
  src: {type: test.source}
  sink: {type: test.sink}
edges: [src.out -> sink.in]
)");
  EXPECT_THAT(d.message, HasSubstr("include file not found: "));
  EXPECT_THAT(d.message, HasSubstr("nowhere.yaml"));
  EXPECT_EQ(d.where.line, 3);
}

TEST_F(LoaderTest, UndefinedVariable) {
  const Diagnostic d = OnlyError(R"(
vars: {count: 4}
nodes:
  src:
    type: test.source
    params:
      count: ${cuont}
  sink: {type: test.sink}
edges: [src.out -> sink.in]
)");
  EXPECT_THAT(d.message, HasSubstr("undefined variable ${cuont} (did you mean 'count'?)"));
  EXPECT_EQ(d.where.line, 7);
}

TEST_F(LoaderTest, VariablesFromDefaultsAndCommandLine) {
  const std::string yaml = R"(
vars: {n: 4}
nodes:
  src: {type: test.source, params: {count: "${n}"}}
  sink: {type: test.sink}
edges: [src.out -> sink.in]
)";
  LoadResult r = Load(yaml);
  ASSERT_TRUE(r.ok()) << Dump(r);
  EXPECT_EQ(r.graph.nodes[0].params.GetInt("count"), 4);
  LoadOptions options;
  options.vars["n"] = "9";
  r = Load(yaml, options);
  ASSERT_TRUE(r.ok()) << Dump(r);
  EXPECT_EQ(r.graph.nodes[0].params.GetInt("count"), 9);
}

TEST_F(LoaderTest, UnusedCommandLineVariableIsAnError) {
  LoadOptions options;
  options.vars["cuont"] = "9";
  const Diagnostic d = OnlyError(kValid, options);
  EXPECT_THAT(d.message, HasSubstr("no graph file uses ${cuont}"));
}

TEST_F(LoaderTest, IncludeWithVariablesAndOverrides) {
  Write("sensors.yaml", R"(
vars: {n: 1}
nodes:
  src: {type: test.source, params: {count: "${n}", rate_hz: 5}}
)");
  LoadResult r = Load(R"(
include:
  - file: sensors.yaml
    vars: {n: 7}
nodes:
  sink: {type: test.sink}
edges: [src.out -> sink.in]
overrides:
  src:
    params: {rate_hz: 20}
)");
  ASSERT_TRUE(r.ok()) << Dump(r);
  const NodeSpec* src = r.graph.FindNode("src");
  ASSERT_NE(src, nullptr);
  EXPECT_EQ(src->params.GetInt("count"), 7);
  EXPECT_DOUBLE_EQ(src->params.GetDouble("rate_hz"), 20.0);
  EXPECT_THAT(src->where.file, HasSubstr("sensors.yaml"));
}

TEST_F(LoaderTest, IncludeCycle) {
  Write("self.yaml", "include: [self.yaml]\n");
  LoadResult r = LoadGraphFile(dir_ / "self.yaml", registry_);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.errors[0].message, HasSubstr("include cycle"));
}

TEST_F(LoaderTest, ErrorsInIncludedFilesNameThatFile) {
  Write("bad.yaml", "nodes:\n  src: {type: test.source, params: {count: x}}\n");
  const Diagnostic d = OnlyError(
      "include: [bad.yaml]\nnodes:\n  sink: {type: test.sink}\nedges: [src.out -> sink.in]\n");
  EXPECT_THAT(d.where.file, HasSubstr("bad.yaml"));
  EXPECT_EQ(d.where.line, 2);
}

TEST_F(LoaderTest, AllErrorsOfAFileAtOnce) {
  LoadResult r = Load(R"(
nodes:
  src: {type: test.source, params: {count: -1, bogus: 1}}
  p: {type: test.pas}
  sink: {type: test.sink, concurrency: sometimes}
edges:
  - src.out -> sink.in
  - src.nope -> sink.in
unknown_section: 1
)");
  EXPECT_EQ(r.errors.size(), 6u) << Dump(r);
  for (size_t i = 1; i < r.errors.size(); ++i)
    EXPECT_LE(r.errors[i - 1].where.line, r.errors[i].where.line);
}

TEST_F(LoaderTest, ParallelOnASerialOnlyNode) {
  const Diagnostic d = OnlyError(R"(
nodes:
  src: {type: test.source}
  sink: {type: test.sink, concurrency: parallel}
edges: [src.out -> sink.in]
)");
  EXPECT_THAT(d.message, HasSubstr("stateful and runs serial only"));
}

TEST_F(LoaderTest, EdgeOptionsAndJoinSettings) {
  LoadResult r = Load(R"(
nodes:
  src: {type: test.source}
  imu: {type: test.imu_source}
  join:
    type: test.join_sink
    join: {policy: exact, tolerance: 0.01, history: 8}
edges:
  - {from: src.out, to: join.cloud, queue: 2, policy: drop_oldest}
  - imu.out -> join.imu
)");
  ASSERT_TRUE(r.ok()) << Dump(r);
  EXPECT_EQ(r.graph.edges[0].queue, 2);
  EXPECT_EQ(r.graph.edges[0].policy, QueuePolicy::kDropOldest);
  const NodeSpec* j = r.graph.FindNode("join");
  EXPECT_EQ(j->join.policy, JoinPolicy::kExactSequence);
  EXPECT_DOUBLE_EQ(j->join.tolerance_s, 0.01);
  EXPECT_EQ(j->join.history, 8);
}

TEST_F(LoaderTest, BadEdgeOptionsAndJoinOnSingleInput) {
  LoadResult r = Load(R"(
nodes:
  src: {type: test.source}
  sink: {type: test.sink, join: nearest}
edges:
  - {from: src.out, to: sink.in, queue: 0, policy: drop_newest}
)");
  ASSERT_EQ(r.errors.size(), 3u) << Dump(r);
  EXPECT_THAT(Dump(r), HasSubstr("has a single input: nothing to join"));
  EXPECT_THAT(Dump(r), HasSubstr("value 0 is out of range [1, 1000000]"));
  EXPECT_THAT(Dump(r), HasSubstr("'drop_newest' is not one of block, drop_oldest"));
}

TEST_F(LoaderTest, ParallelJoinIsAnError) {
  registry_.Add([] {
    NodeType t;
    t.kind = "test.pure_join";
    t.summary = "parallel-safe, two inputs";
    t.inputs = {Port<msgs::PointCloud>("a", ""), Port<msgs::Imu>("b", "")};
    t.parallel_safe = true;
    t.join = JoinPolicy::kExactSequence;
    struct N : Node {
      void Process(ProcessContext&) override {}
    };
    t.make_node = [](const ParamValues&) { return std::make_unique<N>(); };
    return t;
  }());
  const Diagnostic d = OnlyError(R"(
nodes:
  src: {type: test.source}
  imu: {type: test.imu_source}
  j: {type: test.pure_join, concurrency: parallel}
edges: [src.out -> j.a, imu.out -> j.b]
)");
  EXPECT_THAT(d.message, HasSubstr("a node that joins its inputs (join: exact) runs serial"));
  EXPECT_EQ(d.where.line, 5);
}

TEST_F(LoaderTest, SecondYamlDocumentIsAnError) {
  const Diagnostic d = OnlyError(std::string(kValid) + "---\nnodes:\n  x: {type: no.such.type}\n");
  EXPECT_THAT(d.message, HasSubstr("one YAML document; this is document 2"));
}

TEST_F(LoaderTest, DuplicateEdgeIsAnError) {
  const Diagnostic d = OnlyError(R"(
nodes:
  src: {type: test.source}
  sink: {type: test.sink}
edges:
  - src.out -> sink.in
  - src.out -> sink.in
)");
  EXPECT_THAT(d.message, HasSubstr("duplicate edge (first at g.yaml:6:5)"));
  EXPECT_EQ(d.where.line, 7);
}

TEST_F(LoaderTest, OverlongNodeNameIsAnError) {
  const std::string name(65, 'n');
  const Diagnostic d = OnlyError("nodes:\n  " + name + ": {type: test.source}\n");
  EXPECT_THAT(d.message, HasSubstr("must be 1 to 64 letters"));
}

TEST_F(LoaderTest, IntegerBeyondTheFieldsTypeIsOutOfRange) {
  // test.source's count is an int: 2^32 + 1 must not wrap to 1.
  const Diagnostic d = OnlyError(R"(
nodes:
  src: {type: test.source, params: {count: 4294967297}}
  sink: {type: test.sink}
edges: [src.out -> sink.in]
)");
  EXPECT_THAT(d.message, HasSubstr("value 4294967297 is out of range [0, 2147483647]"));
}

TEST_F(LoaderTest, YamlSyntaxErrorHasALine) {
  const Diagnostic d = OnlyError("nodes:\n  src: {type: test.source\n");
  EXPECT_THAT(d.message, HasSubstr("YAML syntax"));
  EXPECT_GT(d.where.line, 0);
}

TEST_F(LoaderTest, MissingGraphFile) {
  LoadResult r = LoadGraphFile(dir_ / "absent.yaml", registry_);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_THAT(r.errors[0].ToString(), HasSubstr("absent.yaml: error: graph file not found"));
}

}  // namespace
}  // namespace navgraph::engine

namespace navgraph::engine {
namespace {

TEST_F(LoaderTest, OddYamlShapesAreErrorsNotCrashes) {
  for (const char* yaml :
       {"[1, 2, 3]\n", "nodes: [a, b]\n", "nodes:\n  ? [a, b]\n  : {type: test.source}\n",
        "nodes:\n  src: test.source\n", "nodes:\n  src: {type: test.source, params: 5}\n",
        "edges: {a: b}\n", "include: [{vars: {}}]\n", "nodes:\n  src: {type: [a]}\n"}) {
    const LoadResult r = Load(yaml);
    EXPECT_FALSE(r.ok()) << yaml;
  }
}

TEST_F(LoaderTest, RecordSectionIsValidated) {
  LoadResult r = Load(std::string(kValid) + R"(
record:
  file: "${out}/run.mcap"
  ports: [src.out]
  compression: lz4
  chunk_size: 65536
)",
                      LoadOptions{{{"out", "/tmp/o"}}});
  ASSERT_TRUE(r.ok()) << Dump(r);
  const RecordSpec& rec = r.graph.record;
  EXPECT_TRUE(rec.present);
  EXPECT_EQ(rec.file, "/tmp/o/run.mcap");
  ASSERT_EQ(rec.ports.size(), 1u);
  EXPECT_EQ(rec.ports[0].ToString(), "src.out");
  EXPECT_EQ(rec.compression, "lz4");
  EXPECT_EQ(rec.chunk_size, 65536);
  EXPECT_FALSE(Load(kValid).graph.record.present);
}

TEST_F(LoaderTest, RecordSectionErrorsNameTheEntry) {
  LoadResult r = Load(std::string(kValid) + R"(
record:
  ports: [src.ot, nosuch.out, src.out, src.out, badly]
  compression: zstandard
  chunk_size: 10
  every: 1
)");
  const std::string all = Dump(r);
  EXPECT_THAT(all, HasSubstr("g.yaml:12:11: error: record.ports[0]: node 'src' (test.source) has "
                             "no output port 'ot'"));
  EXPECT_THAT(all, HasSubstr("record.ports[1]: unknown node 'nosuch'"));
  EXPECT_THAT(all, HasSubstr("record.ports[3]: 'src.out' is listed twice"));
  EXPECT_THAT(all, HasSubstr("record.ports[4]: expected 'node.port', got 'badly'"));
  EXPECT_THAT(all, HasSubstr("record.compression: 'zstandard' is not one of none, zstd, lz4"));
  EXPECT_THAT(all, HasSubstr("record.chunk_size: value 10 is out of range"));
  EXPECT_THAT(all, HasSubstr("every"));
  EXPECT_EQ(r.errors.size(), 7u) << all;
}

TEST_F(LoaderTest, RecordInAnIncludedFileIsAnError) {
  Write("rec_inc.yaml", "record: {file: x.mcap}\n");
  const Diagnostic d = OnlyError(std::string(kValid) + "include: [rec_inc.yaml]\n");
  EXPECT_THAT(
      d.ToString(),
      HasSubstr("rec_inc.yaml:1:9: error: record: 'record' belongs in the top-level graph file"));
}

// yaml-cpp 0.7's LoadAll loops forever on these (found by the fuzzer): they must be
// syntax errors at the offending character.
TEST_F(LoaderTest, StrayCommaIsASyntaxErrorNotAHang) {
  EXPECT_EQ(OnlyError(",").ToString(), "g.yaml:1:1: error: YAML syntax: unexpected ','");
  EXPECT_EQ(OnlyError("# a comment\n  , nodes").ToString(),
            "g.yaml:2:3: error: YAML syntax: unexpected ','");
  Write("comma.yaml", "  ,\n");
  LoadResult r = LoadGraphFile(dir_ / "comma.yaml", registry_);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_THAT(r.errors[0].ToString(),
              HasSubstr("comma.yaml:1:3: error: YAML syntax: unexpected ','"));
}

}  // namespace
}  // namespace navgraph::engine
