// `navgraph optimize` as a user runs it: a real benchmark file to the best known χ²,
// the optimised graph and the JSON summary written, a bad file named by file:line.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mapping/pose_graph_io.hpp"
#include "support/process.hpp"

namespace navgraph {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using Result = testing_support::RunResult;
using testing_support::Slurp;

fs::path TempDir() {
  const fs::path d =
      fs::path(::testing::TempDir()) / ("optimize_cli_test." + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

// Runs the binary with arguments (no shell), capturing stdout and stderr.
Result Navgraph(const std::vector<std::string>& args) {
  return testing_support::Run(NAVGRAPH_BINARY, args, TempDir());
}

const std::string kTiny = std::string(NAVGRAPH_DATA_DIR) + "/posegraphs/tinyGrid3D.g2o";

TEST(OptimizeCli, TinyGrid3DReachesTheBestKnownChi2AndWritesItsOutputs) {
  const fs::path dir = TempDir();
  const fs::path out = dir / "tiny_opt.g2o", json_path = dir / "summary.json";
  const Result r = Navgraph({"optimize", kTiny, "--out", out.string(), "--summary-json",
                             json_path.string(), "--method", "lm"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("vertices:      9"));
  EXPECT_THAT(r.out, HasSubstr("edges:         11"));
  EXPECT_THAT(r.out, HasSubstr("dimension:     SE3"));
  EXPECT_THAT(r.out, HasSubstr("termination:   converged"));
  const auto summary = nlohmann::json::parse(Slurp(json_path));
  EXPECT_NEAR(summary["final_chi2"].get<double>(), 6.727882, 6.727882 * 1e-6);
  EXPECT_GT(summary["initial_chi2"].get<double>(), summary["final_chi2"].get<double>());
  EXPECT_EQ(summary["termination"], "converged");
  EXPECT_EQ(summary["per_iteration"].size(), summary["iterations"].get<size_t>());
  // The written graph holds the optimum: reading it back gives the same χ².
  const mapping::G2oFile back = mapping::ReadG2o(out.string());
  EXPECT_NEAR(back.graph3d.Chi2(), summary["final_chi2"].get<double>(), 1e-9);
  // Quiet: nothing on stdout.
  const Result q = Navgraph({"optimize", kTiny, "-q"});
  EXPECT_EQ(q.code, 0) << q.err;
  EXPECT_EQ(q.out, "");
}

TEST(OptimizeCli, ABadFileExitsWith2AndNamesFileAndLine) {
  const fs::path bad = TempDir() / "bad.g2o";
  std::ofstream(bad) << "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0 -1\n";
  const Result r = Navgraph({"optimize", bad.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr(bad.string() + ":3: EDGE_SE2 0 1: the information matrix is not "
                                              "positive definite"));
  const Result missing = Navgraph({"optimize", (TempDir() / "missing.g2o").string()});
  EXPECT_EQ(missing.code, 2);
  EXPECT_THAT(missing.err, HasSubstr("cannot open"));
  const Result usage = Navgraph({"optimize", kTiny, "--method", "newton"});
  EXPECT_EQ(usage.code, 2);
}

}  // namespace
}  // namespace navgraph
