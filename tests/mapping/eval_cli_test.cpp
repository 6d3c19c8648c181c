// `navgraph eval` end to end on a tiny synthetic run: a truth directory as the simulator
// writes it (for the small scenario's world) and a run whose map lies on the true surfaces
// with known offsets, a pedestrian's points and a few ghosts, and whose trajectory is the
// truth shifted by 0.1 m.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/cloud_io.hpp"
#include "io/tum.hpp"
#include "navgraph/msgs/messages.hpp"
#include "sim/core/scenario.hpp"
#include "sim/core/simulator.hpp"
#include "support/process.hpp"

namespace navgraph::mapping {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

using Result = testing_support::RunResult;
using testing_support::Slurp;

Result Navgraph(const std::vector<std::string>& args) {
  return testing_support::Run(NAVGRAPH_BINARY, args,
                              fs::path(::testing::TempDir()) / "navgraph_eval_cli");
}

constexpr int64_t kT0 = 1780304400'000000000LL;
constexpr size_t kOnSurface = 400, kRaised = 400, kPedestrian = 3, kGhosts = 4;
constexpr double kRaise = 0.08;

class EvalCli : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::path(::testing::TempDir()) / ("eval_cli_" + std::to_string(getpid())));
    fs::remove_all(*root_);
    const fs::path truth = *root_ / "sim", run = *root_ / "run";
    fs::create_directories(truth / "ground_truth");
    fs::create_directories(run);
    const std::string scenario = NAVGRAPH_SOURCE_DIR "/graphs/scenarios/small.yaml";
    const sim::Simulator simulator(sim::LoadScenario(scenario));
    const sim::WorldMesh& mesh = simulator.mesh();
    const Eigen::Vector2d start = simulator.route()[0];
    const Eigen::Vector2d dir = (simulator.route()[1] - start).normalized();

    // Truth: 2 s at 100 Hz along the route's first leg at 1 m/s; the lidar 1.5 m up.
    std::vector<io::TrajectoryPoint> base, lidar, estimate;
    const Eigen::Quaterniond q(
        Eigen::AngleAxisd(std::atan2(dir.y(), dir.x()), Eigen::Vector3d::UnitZ()));
    for (int i = 0; i <= 200; ++i) {
      io::TrajectoryPoint p;
      p.stamp_ns = kT0 + i * 10'000'000LL;
      p.position = Eigen::Vector3d(start.x(), start.y(), 0) +
                   0.01 * i * Eigen::Vector3d(dir.x(), dir.y(), 0);
      p.orientation = q;
      base.push_back(p);
      p.position.z() += 1.5;
      lidar.push_back(p);
    }
    io::WriteTum(truth / "ground_truth" / "trajectory.tum", base);
    io::WriteTum(truth / "ground_truth" / "lidar.tum", lidar);
    // The estimate: 10 Hz, 5 ms after the truth's samples (interpolated), 0.1 m off along y.
    for (size_t i = 0; i + 1 < base.size(); i += 10) {
      io::TrajectoryPoint p = base[i];
      p.stamp_ns += 5'000'000;
      p.position = 0.5 * (base[i].position + base[i + 1].position) + Eigen::Vector3d(0, 0.1, 0);
      estimate.push_back(p);
    }
    io::WriteTum(run / "trajectory.tum", estimate);
    std::vector<io::TrajectoryPoint> lidar_estimate;
    for (size_t i = 0; i < base.size(); i += 10) lidar_estimate.push_back(lidar[i]);
    io::WriteTum(run / "lidar_trajectory.tum", lidar_estimate);

    // A standing pedestrian 3 m along the route, and one who never comes near the map.
    std::ofstream actors(truth / "ground_truth" / "actors.csv");
    actors << "stamp_ns,id,kind,activity,group,x,y,z,heading,vx,vy,height,width\n";
    const Eigen::Vector2d person = start + 3.0 * dir;
    for (int k = 0; k < 20; ++k) {
      actors << kT0 + k * 100'000'000LL << ",3,pedestrian,standing,-1," << person.x() << ","
             << person.y() << ",0,0,0,0,1.7,0.45\n";
      actors << kT0 + k * 100'000'000LL << ",4,pedestrian,walking,-1,-5000," << k
             << ",0,1.5708,0,1,1.7,0.45\n";
    }
    actors.close();
    std::ofstream(truth / "summary.json")
        << json{{"scenario", {{"name", "small"}, {"file", scenario}}}}.dump() << "\n";

    // The map: triangle centroids (on the surface), road centroids raised 8 cm along the
    // normal, the pedestrian's points 0.9 m above the road, and ghosts 200 m up.
    std::vector<msgs::Point> map;
    const auto add = [&](const Eigen::Vector3f& p) {
      msgs::Point m;
      m.x = p.x();
      m.y = p.y();
      m.z = p.z();
      map.push_back(m);
    };
    const size_t step = mesh.size() / kOnSurface;
    for (size_t t = 0, n = 0; t < mesh.size() && n < kOnSurface; t += step, ++n) {
      const auto& tri = mesh.triangles[t];
      add((mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.f);
    }
    size_t raised = 0;
    for (size_t t = 0; t < mesh.size() && raised < kRaised; ++t) {
      if (mesh.label[t] != static_cast<uint16_t>(msgs::PointLabel::kRoad)) continue;
      const auto& tri = mesh.triangles[t];
      const Eigen::Vector3f a = mesh.vertices[tri[0]], b = mesh.vertices[tri[1]],
                            c = mesh.vertices[tri[2]];
      const Eigen::Vector3f n = (b - a).cross(c - a);
      // Flat, no edge under 1 m: the raised centroid is nearest to its own triangle.
      if (std::abs(n.normalized().z()) < 0.99f || (b - a).norm() < 1.f || (c - b).norm() < 1.f ||
          (a - c).norm() < 1.f)
        continue;
      add((a + b + c) / 3.f + static_cast<float>(kRaise) * n.normalized());
      ++raised;
    }
    ASSERT_EQ(raised, kRaised);
    for (size_t k = 0; k < kPedestrian; ++k)
      add(Eigen::Vector3f(person.x() + 0.1f * k, person.y(), 0.9f));
    for (size_t k = 0; k < kGhosts; ++k) add(Eigen::Vector3f(start.x() + k, start.y(), 200.f));
    io::WritePcd(run / "map.pcd", map);
    // The same as two tiles.
    fs::create_directories(run / "tiles");
    const std::vector<msgs::Point> half1(map.begin(), map.begin() + map.size() / 2),
        half2(map.begin() + map.size() / 2, map.end());
    io::WritePcd(run / "tiles" / "0.pcd", half1);
    io::WritePcd(run / "tiles" / "1.pcd", half2);
    io::WritePcd(run / "empty.pcd", {});
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  static fs::path Run() { return *root_ / "run"; }
  static fs::path Truth() { return *root_ / "sim"; }
  static fs::path* root_;
};
fs::path* EvalCli::root_ = nullptr;

TEST_F(EvalCli, ScoresTheSyntheticRun) {
  const fs::path png = *root_ / "map.png";
  const Result r =
      Navgraph({"eval", Run().string(), "--truth", Truth().string(), "--png", png.string()});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_THAT(r.out, HasSubstr("ATE translation"));
  EXPECT_THAT(r.out, HasSubstr("surface distance"));
  EXPECT_THAT(r.out, HasSubstr("dynamic points: 3 pedestrian"));
  EXPECT_TRUE(fs::file_size(png) > 1000);
  const json j = json::parse(Slurp(Run() / "eval.json"));

  const json& t = j["trajectory"];
  EXPECT_EQ(t["estimate_poses"], 20);
  EXPECT_EQ(t["associated"], 20);
  EXPECT_EQ(t["interpolated"], 20);
  EXPECT_NEAR(t["ate_translation_m"]["rmse"].get<double>(), 0.1, 1e-5);
  EXPECT_NEAR(t["ate_translation_m"]["max"].get<double>(), 0.1, 1e-5);
  EXPECT_NEAR(t["truth_path_length_m"].get<double>(), 2.0, 1e-5);
  EXPECT_NEAR(t["rpe_per_frame_translation_m"]["max"].get<double>(), 0.0, 1e-5);
  EXPECT_EQ(t["rpe_segments"][0]["segments"], 0);  // 2 m < 10 m
  EXPECT_TRUE(t["rpe_segments"][0]["translation_percent"].is_null());

  const json& m = j["map"];
  const size_t total = kOnSurface + kRaised + kPedestrian + kGhosts;
  EXPECT_EQ(m["points"], total);
  EXPECT_EQ(m["off_surface"], kGhosts);
  EXPECT_EQ(m["on_surface"], total - kGhosts);
  // Within 5 cm: the centroids, and the few raised road points that have something nearer
  // than their road 8 cm below (a parked car's body or wheel over them).
  const double w5 = m["within"][0]["share_of_on_surface"];
  const double on = static_cast<double>(total - kGhosts);
  EXPECT_GE(w5, kOnSurface / on - 1e-12);
  EXPECT_LE(w5, (kOnSurface + 0.05 * kRaised) / on);
  const double w10 = m["within"][1]["share_of_on_surface"];
  EXPECT_NEAR(w10, (kOnSurface + kRaised) / on, 1e-12);
  EXPECT_NEAR(m["surface_distance_m"]["max"].get<double>(), 0.9, 0.13);  // the person's points
  bool road = false;
  for (const auto& c : m["per_class"])
    if (c["name"] == "road") {
      road = true;
      EXPECT_GE(c["distance_m"]["count"].get<double>(), 0.95 * kRaised);
    }
  EXPECT_TRUE(road);

  const json& d = j["dynamic_points"];
  EXPECT_EQ(d["pedestrian_points"], kPedestrian);
  EXPECT_EQ(d["pedestrians_with_points"], 1);
  EXPECT_EQ(d["pedestrians_in_truth"], 2);
  EXPECT_EQ(d["car_points"], 0);
  EXPECT_EQ(j["inputs"]["scenario_name"], "small");
  EXPECT_EQ(j["inputs"]["truth_frame"], "base");
}

TEST_F(EvalCli, AlignmentAndTruthFrameAndTiles) {
  const fs::path report = *root_ / "se3.json";
  Result r = Navgraph({"eval", Run().string(), "--truth", Truth().string(), "--align", "se3",
                       "--map", (Run() / "tiles").string(), "--report", report.string(), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  json j = json::parse(Slurp(report));
  EXPECT_NEAR(j["trajectory"]["ate_translation_m"]["rmse"].get<double>(), 0.0, 1e-5);
  EXPECT_EQ(j["map"]["points"], kOnSurface + kRaised + kPedestrian + kGhosts);
  EXPECT_EQ(j["inputs"]["map_files"].size(), 2u);

  r = Navgraph({"eval", Run().string(), "--truth", Truth().string(), "--no-map", "--trajectory",
                (Run() / "lidar_trajectory.tum").string(), "--truth-frame", "auto", "--report",
                report.string(), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  j = json::parse(Slurp(report));
  EXPECT_EQ(j["inputs"]["truth_frame"], "lidar");
  EXPECT_NEAR(j["trajectory"]["ate_translation_m"]["max"].get<double>(), 0.0, 1e-5);
  EXPECT_FALSE(j.contains("map"));
}

// A merged map's trajectory against the truths of its runs: a second run an hour later
// (the same drive, shifted in time). Joined, the ATE is the one run's; the runs' junction
// is no RPE pair; the same truth twice is an error.
TEST_F(EvalCli, ScoresAMergedTrajectoryAgainstSeveralTruths) {
  const fs::path truth2 = *root_ / "sim2", merged = *root_ / "merged";
  fs::create_directories(truth2 / "ground_truth");
  fs::create_directories(merged);
  constexpr int64_t kHour = 3600'000000000LL;
  const auto shifted = [&](const fs::path& from, const fs::path& to) {
    auto t = io::ReadTum(from);
    for (auto& p : t) p.stamp_ns += kHour;
    io::WriteTum(to, t);
    return t;
  };
  shifted(Truth() / "ground_truth" / "trajectory.tum", truth2 / "ground_truth" / "trajectory.tum");
  shifted(Truth() / "ground_truth" / "lidar.tum", truth2 / "ground_truth" / "lidar.tum");
  fs::copy_file(Truth() / "summary.json", truth2 / "summary.json");
  auto both = io::ReadTum(Run() / "trajectory.tum");
  const size_t one = both.size();
  // The second run 0.1 m off the other way: were the junction an RPE pair, it would
  // carry 0.2 m.
  auto second = shifted(Run() / "trajectory.tum", merged / "second.tum");
  for (auto& p : second) p.position.y() -= 0.2;
  both.insert(both.end(), second.begin(), second.end());
  io::WriteTum(merged / "trajectory.tum", both);

  const fs::path report = merged / "eval.json";
  Result r = Navgraph({"eval", merged.string(), "--truth", Truth().string(), truth2.string(),
                       "--no-map", "--report", report.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(Slurp(report));
  EXPECT_EQ(j["trajectory"]["associated"].get<size_t>(), 2 * one);
  EXPECT_NEAR(j["trajectory"]["ate_translation_m"]["rmse"].get<double>(), 0.1, 1e-3);
  EXPECT_LT(j["trajectory"]["rpe_per_frame_translation_m"]["max"].get<double>(), 0.01);
  EXPECT_NEAR(j["trajectory"]["truth_path_length_m"].get<double>(), 4.0, 1e-6);  // 2 × 2 m
  EXPECT_EQ(j["inputs"]["truth_dirs"].size(), 2u);

  r = Navgraph(
      {"eval", merged.string(), "--truth", Truth().string(), Truth().string(), "--no-map"});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("overlap in time"));
}

TEST_F(EvalCli, BadInputsGiveClearErrors) {
  const std::string truth = Truth().string();
  Result r = Navgraph({"eval", (*root_ / "nowhere").string(), "--truth", truth});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("nowhere: no such run directory"));

  r = Navgraph({"eval", Run().string(), "--truth", Run().string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("not a simulator output"));

  r = Navgraph(
      {"eval", Run().string(), "--truth", truth, "--trajectory", (*root_ / "x.tum").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("x.tum: no such trajectory"));

  const fs::path bad = *root_ / "bad.tum";
  std::ofstream(bad) << "# t x y z qx qy qz qw\n" << kT0 / 1000000000 << " 0 0 0 0 0 0 1\n1 2 3\n";
  r = Navgraph({"eval", Run().string(), "--truth", truth, "--trajectory", bad.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("bad.tum:3: expected 8 fields"));

  r = Navgraph({"eval", Run().string(), "--truth", truth, "--map", (Run() / "empty.pcd").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("empty.pcd: the map has no (finite) points"));

  r = Navgraph({"eval", Run().string(), "--truth", truth, "--map", (*root_ / "no.pcd").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("no.pcd: no such file"));

  r = Navgraph(
      {"eval", Run().string(), "--truth", truth, "--scenario", (*root_ / "s.yaml").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("s.yaml"));

  // Stamps of another clock: nothing associates.
  const fs::path other = *root_ / "other.tum";
  io::WriteTum(other, std::vector<io::TrajectoryPoint>(1));
  r = Navgraph(
      {"eval", Run().string(), "--truth", truth, "--no-map", "--trajectory", other.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("only 0 of 1 estimated poses"));

  r = Navgraph({"eval", Run().string(), "--truth", truth, "--align", "sim3"});
  EXPECT_EQ(r.code, 2);
}

}  // namespace
}  // namespace navgraph::mapping
