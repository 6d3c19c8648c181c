// g2o pose-graph files: round trips, chaining of edges-only files, and every bad input
// named by file:line.

#include "mapping/pose_graph_io.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "mapping/pose_graph_math.hpp"
#include "pose_graph_synthetic.hpp"

namespace navgraph::mapping {
namespace {

using ::testing::HasSubstr;

G2oFile Parse(const std::string& text, const G2oReadOptions& options = {}) {
  std::istringstream in(text);
  return ParseG2o(in, "test.g2o", options);
}

// The message of the error Parse throws, "" when none.
std::string ErrorOf(const std::string& text) {
  try {
    Parse(text);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(G2oIo, RoundTrip2D) {
  auto s = testing::MakeLoop2D(20, 2, 0.05, 0.01, 1);
  s.graph.SetFixed(3, true);
  s.graph.Optimize();  // non-trivial estimates
  std::stringstream text;
  WriteG2o(text, s.graph);
  const G2oFile f = Parse(text.str());
  ASSERT_EQ(f.dimension, 2);
  const PoseGraph2D& g = f.graph2d;
  ASSERT_EQ(g.NumVertices(), s.graph.NumVertices());
  ASSERT_EQ(g.NumEdges(), s.graph.NumEdges());
  EXPECT_EQ(f.fixed, std::vector<int>{3});
  for (int i = 0; i < g.NumVertices(); ++i) {
    const auto &a = g.vertices()[i], &b = s.graph.vertices()[i];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.fixed, b.fixed);
    EXPECT_EQ(a.state.t, b.state.t);
    EXPECT_EQ(a.state.theta, b.state.theta);
  }
  for (int k = 0; k < g.NumEdges(); ++k) {
    const auto &a = g.edges()[k], &b = s.graph.edges()[k];
    EXPECT_EQ(a.from, b.from);
    EXPECT_EQ(a.to, b.to);
    EXPECT_EQ(a.measurement.x, b.measurement.x);
    EXPECT_EQ(a.measurement.y, b.measurement.y);
    EXPECT_EQ(a.measurement.theta, b.measurement.theta);
    EXPECT_EQ(a.information, b.information);
  }
  EXPECT_EQ(g.Chi2(), s.graph.Chi2());
}

TEST(G2oIo, RoundTrip3D) {
  auto s = testing::MakeLoop3D(15, 2, 0.05, 0.01, 2);
  s.graph.Optimize();
  std::stringstream text;
  WriteG2o(text, s.graph);
  const G2oFile f = Parse(text.str());
  ASSERT_EQ(f.dimension, 3);
  const PoseGraph3D& g = f.graph3d;
  ASSERT_EQ(g.NumVertices(), s.graph.NumVertices());
  ASSERT_EQ(g.NumEdges(), s.graph.NumEdges());
  for (int i = 0; i < g.NumVertices(); ++i) {
    const auto &a = g.vertices()[i], &b = s.graph.vertices()[i];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.state.t, b.state.t);
    // The quaternion is renormalised on reading: equal to rounding.
    EXPECT_LT((a.state.q.coeffs() - b.state.q.coeffs()).norm(), 1e-15);
  }
  for (int k = 0; k < g.NumEdges(); ++k) {
    const auto &a = g.edges()[k], &b = s.graph.edges()[k];
    EXPECT_EQ(a.from, b.from);
    EXPECT_EQ(a.to, b.to);
    EXPECT_TRUE(a.measurement.isApprox(b.measurement, 1e-14));
    EXPECT_EQ(a.information, b.information);
  }
  EXPECT_NEAR(g.Chi2(), s.graph.Chi2(), 1e-9 * s.graph.Chi2());
}

TEST(G2oIo, WritesAndReadsAFile) {
  auto s = testing::MakeLoop3D(10, 2, 0.05, 0.01, 3);
  const std::string path = ::testing::TempDir() + "/pose_graph_io_test.g2o";
  WriteG2o(path, s.graph);
  const G2oFile f = ReadG2o(path);
  EXPECT_EQ(f.graph3d.NumEdges(), s.graph.NumEdges());
  EXPECT_THROW(WriteG2o("/nonexistent-dir/x.g2o", s.graph), std::runtime_error);
  try {
    ReadG2o("/nonexistent-dir/x.g2o");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent-dir/x.g2o: cannot open"));
  }
}

TEST(G2oIo, EdgesOnlyAreChainedAlongASpanningTree) {
  // A square: 0 → 1 → 2 → 3 by odometry, 3 → 0 closes the loop; from vertex 0 at the
  // origin, each vertex is its parent composed with the edge.
  const std::string text =
      "EDGE_SE2 0 1 1 0 1.5707963267948966 1 0 0 1 0 1\n"
      "EDGE_SE2 1 2 1 0 1.5707963267948966 1 0 0 1 0 1\n"
      "EDGE_SE2 2 3 1 0 1.5707963267948966 1 0 0 1 0 1\n"
      "EDGE_SE2 3 0 1 0 1.5707963267948966 1 0 0 1 0 1\n";
  for (auto guess : {InitialGuess::kBreadthFirst, InitialGuess::kOdometry}) {
    const G2oFile f = Parse(text, {guess});
    EXPECT_EQ(f.vertex_lines, 0);
    EXPECT_EQ(f.chained_vertices, 4);
    const PoseGraph2D& g = f.graph2d;
    ASSERT_EQ(g.NumVertices(), 4);
    EXPECT_NEAR(g.Estimate(1).x, 1.0, 1e-12);
    EXPECT_NEAR(g.Estimate(1).y, 0.0, 1e-12);
    EXPECT_NEAR(g.Estimate(2).x, 1.0, 1e-12);
    EXPECT_NEAR(g.Estimate(2).y, 1.0, 1e-12);
    // Vertex 3: by odometry from 2, or (breadth-first) backwards through edge 3 → 0.
    EXPECT_NEAR(g.Estimate(3).x, 0.0, 1e-12);
    EXPECT_NEAR(g.Estimate(3).y, 1.0, 1e-12);
    EXPECT_NEAR(g.Estimate(3).theta, -std::numbers::pi / 2, 1e-12);
    EXPECT_NEAR(g.Chi2(), 0.0, 1e-20);
  }
}

TEST(G2oIo, OdometryAndBreadthFirstDifferWhenTheLoopDisagrees) {
  // The loop closure 3 → 0 says 3 is at (0, 1.2): breadth-first takes it, odometry not.
  const std::string text =
      "EDGE_SE2 0 1 1 0 1.5707963267948966 1 0 0 1 0 1\n"
      "EDGE_SE2 1 2 1 0 1.5707963267948966 1 0 0 1 0 1\n"
      "EDGE_SE2 2 3 1 0 1.5707963267948966 1 0 0 1 0 1\n"
      "EDGE_SE2 3 0 1.2 0 1.5707963267948966 1 0 0 1 0 1\n";
  EXPECT_NEAR(Parse(text, {InitialGuess::kBreadthFirst}).graph2d.Estimate(3).y, 1.2, 1e-12);
  EXPECT_NEAR(Parse(text, {InitialGuess::kOdometry}).graph2d.Estimate(3).y, 1.0, 1e-12);
}

TEST(G2oIo, EdgesOnlyCsailFromTheSharedData) {
  const G2oFile f = ReadG2o(std::string(NAVGRAPH_DATA_DIR) + "/posegraphs/CSAIL.g2o");
  EXPECT_EQ(f.dimension, 2);
  EXPECT_EQ(f.graph2d.NumVertices(), 1045);
  EXPECT_EQ(f.graph2d.NumEdges(), 1172);
  EXPECT_EQ(f.chained_vertices, 1045);
}

struct BadCase {
  const char* name;
  std::string text;
  std::string expected;  // a substring of the message, file:line included
};

class G2oBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(G2oBadInput, NamesFileLineAndToken) {
  const std::string message = ErrorOf(GetParam().text);
  EXPECT_THAT(message, HasSubstr(GetParam().expected)) << message;
}

const char* kV2 = "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\n";
const char* kE2 = "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n";
const char* kQ = " 0 0 0 1";

INSTANTIATE_TEST_SUITE_P(
    AllCases, G2oBadInput,
    ::testing::Values(
        BadCase{"UnknownTag", std::string(kV2) + "VERTEX_XYZ 3 0 0 0\n",
                "test.g2o:3: unknown tag 'VERTEX_XYZ'"},
        BadCase{"MissingVertex", std::string(kV2) + "EDGE_SE2 0 7 1 0 0 1 0 0 1 0 1\n",
                "test.g2o:3: edge 0 -> 7: vertex 7 is not declared by any VERTEX_SE2 line"},
        BadCase{"Nan", std::string(kV2) + "EDGE_SE2 0 1 nan 0 0 1 0 0 1 0 1\n",
                "test.g2o:3: EDGE_SE2: dx 'nan' is not finite"},
        BadCase{"Inf", "VERTEX_SE2 0 0 inf 0\n", "test.g2o:1: VERTEX_SE2: y 'inf' is not finite"},
        BadCase{"NotANumber", "VERTEX_SE2 0 0 1.5x 0\n",
                "test.g2o:1: VERTEX_SE2: y '1.5x' is not a number"},
        BadCase{"BadId", "VERTEX_SE2 a 0 0 0\n",
                "test.g2o:1: VERTEX_SE2: id 'a' is not an integer vertex id"},
        BadCase{"TooFewFields", std::string(kV2) + "EDGE_SE2 0 1 1 0 0 1 0 0 1 0\n",
                "test.g2o:3: EDGE_SE2: expected 11 fields"},
        BadCase{"TooManyFields", "VERTEX_SE2 0 0 0 0 9\n",
                "test.g2o:1: VERTEX_SE2: expected 4 fields (id x y theta), got 5"},
        BadCase{"NotPositiveDefinite", std::string(kV2) + "EDGE_SE2 0 1 1 0 0 1 2 0 1 0 1\n",
                "test.g2o:3: EDGE_SE2 0 1: the information matrix is not positive definite"},
        BadCase{"Disconnected",
                std::string(kV2) + kE2 + "VERTEX_SE2 2 0 0 0\nVERTEX_SE2 3 0 0 0\n" +
                    "EDGE_SE2 2 3 1 0 0 1 0 0 1 0 1\n",
                "test.g2o:4: the graph is not connected: 2 components; vertex 2 cannot be "
                "reached from vertex 0"},
        BadCase{"Mixed", std::string(kV2) + "VERTEX_SE3:QUAT 2 0 0 0" + kQ + "\n",
                "test.g2o:3: VERTEX_SE3:QUAT is 3D, but line 1 made this a 2D graph"},
        BadCase{"Duplicate", std::string(kV2) + "VERTEX_SE2 1 5 5 0\n",
                "test.g2o:3: VERTEX_SE2 1: duplicate vertex id (first declared on line 2)"},
        BadCase{"ZeroQuaternion", "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 0\n",
                "test.g2o:1: VERTEX_SE3:QUAT: the quaternion (0 0 0 0) has zero norm"},
        BadCase{"NotPositiveDefinite3D",
                "VERTEX_SE3:QUAT 0 0 0 0" + std::string(kQ) + "\nVERTEX_SE3:QUAT 1 1 0 0" + kQ +
                    "\nEDGE_SE3:QUAT 0 1 1 0 0" + kQ +
                    " 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 -1\n",
                "test.g2o:3: EDGE_SE3:QUAT 0 1: the information matrix is not positive definite"},
        BadCase{"FixUnknown", std::string(kV2) + kE2 + "FIX 9\n",
                "test.g2o:4: FIX 9: no such vertex"},
        BadCase{"SelfLoop", std::string(kV2) + "EDGE_SE2 1 1 1 0 0 1 0 0 1 0 1\n",
                "test.g2o:3: edge 1 -> 1 connects a vertex to itself"},
        BadCase{"Empty", "# nothing\n\n", "test.g2o: no vertices or edges"},
        BadCase{"Edge3DFieldCount", "EDGE_SE3:QUAT 0 1 1 0 0" + std::string(kQ) + "\n",
                "test.g2o:1: EDGE_SE3:QUAT: expected 30 fields"}),
    [](const ::testing::TestParamInfo<BadCase>& p) { return p.param.name; });

TEST(G2oIo, GoodInputWithCommentsAndBlankLinesParses) {
  const std::string text =
      std::string("# a comment\n\n") + kV2 + kE2 + "FIX 0\n" + "VERTEX_SE3:QUAT_IS_NOT_HERE\n";
  EXPECT_THAT(ErrorOf(text), HasSubstr("test.g2o:7: unknown tag"));
  const G2oFile f = Parse(std::string(kV2) + kE2);
  EXPECT_EQ(f.graph2d.NumVertices(), 2);
  // The 3D information's 21 entries are read as the upper triangle, row by row.
  const G2oFile g = Parse("EDGE_SE3:QUAT 0 1 1 0 0" + std::string(kQ) +
                          " 1 0.1 0 0 0 0 2 0 0 0 0 3 0 0 0 4 0 0 5 0.2 6\n");
  const auto& info = g.graph3d.edges()[0].information;
  EXPECT_EQ(info(0, 1), 0.1);
  EXPECT_EQ(info(1, 0), 0.1);
  EXPECT_EQ(info(4, 5), 0.2);
  EXPECT_EQ(info(5, 5), 6.0);
  EXPECT_EQ(info(3, 3), 4.0);
}

}  // namespace
}  // namespace navgraph::mapping
