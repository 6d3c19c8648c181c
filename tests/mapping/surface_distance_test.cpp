// Map-to-surface distances against meshes with known answers: a ground plane and a box.
#include "mapping/eval/surface_distance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "navgraph/msgs/messages.hpp"

namespace navgraph::mapping {
namespace {

using msgs::PointLabel;

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<uint16_t> labels;
  void Quad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
            const Eigen::Vector3f& d, PointLabel label) {
    const uint32_t o = static_cast<uint32_t>(vertices.size());
    vertices.insert(vertices.end(), {a, b, c, d});
    triangles.push_back({o, o + 1, o + 2});
    triangles.push_back({o, o + 2, o + 3});
    labels.insert(labels.end(), 2, static_cast<uint16_t>(label));
  }
};

// Ground z = 0 over [-50, 50]^2 and a 4 × 2 × 3 m box (building) standing on it at
// [10, 14] × [0, 2] × [0, 3] (walls and roof, no floor).
Mesh Scene() {
  Mesh m;
  m.Quad({-50, -50, 0}, {50, -50, 0}, {50, 50, 0}, {-50, 50, 0}, PointLabel::kRoad);
  const float x0 = 10, x1 = 14, y0 = 0, y1 = 2, h = 3;
  m.Quad({x0, y0, 0}, {x1, y0, 0}, {x1, y0, h}, {x0, y0, h}, PointLabel::kBuilding);
  m.Quad({x1, y0, 0}, {x1, y1, 0}, {x1, y1, h}, {x1, y0, h}, PointLabel::kBuilding);
  m.Quad({x1, y1, 0}, {x0, y1, 0}, {x0, y1, h}, {x1, y1, h}, PointLabel::kBuilding);
  m.Quad({x0, y1, 0}, {x0, y0, 0}, {x0, y0, h}, {x0, y1, h}, PointLabel::kBuilding);
  m.Quad({x0, y0, h}, {x1, y0, h}, {x1, y1, h}, {x0, y1, h}, PointLabel::kBuilding);
  return m;
}

TEST(ClosestPointOnTriangle, RegionsOfATriangle) {
  const Eigen::Vector3f a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_TRUE(
      ClosestPointOnTriangle({0.2f, 0.2f, 5}, a, b, c).isApprox(Eigen::Vector3f(0.2f, 0.2f, 0)));
  EXPECT_TRUE(ClosestPointOnTriangle({-1, -1, 0}, a, b, c).isApprox(a));
  EXPECT_TRUE(ClosestPointOnTriangle({2, -1, 0}, a, b, c).isApprox(b));
  EXPECT_TRUE(ClosestPointOnTriangle({-1, 3, 1}, a, b, c).isApprox(c));
  EXPECT_TRUE(ClosestPointOnTriangle({0.5f, -2, 0}, a, b, c).isApprox(Eigen::Vector3f(0.5f, 0, 0)));
  EXPECT_TRUE(ClosestPointOnTriangle({1, 1, 0}, a, b, c).isApprox(Eigen::Vector3f(0.5f, 0.5f, 0)));
  // Degenerate: all on a line.
  EXPECT_TRUE(ClosestPointOnTriangle({0.5f, 1, 0}, a, b, Eigen::Vector3f(2, 0, 0))
                  .isApprox(Eigen::Vector3f(0.5f, 0, 0)));
}

TEST(SurfaceDistance, KnownDistancesToGroundAndBox) {
  const Mesh m = Scene();
  const SurfaceDistance sd(m.vertices, m.triangles);
  EXPECT_EQ(sd.triangles(), 12u);
  struct Case {
    Eigen::Vector3f p;
    float d;
    PointLabel label;
  };
  const Case cases[] = {
      {{0, 0, 0}, 0.f, PointLabel::kRoad},                 // on the ground
      {{-3, 7, 0.25f}, 0.25f, PointLabel::kRoad},          // above it
      {{5, 5, -0.4f}, 0.4f, PointLabel::kRoad},            // below it
      {{12, -0.1f, 1.5f}, 0.1f, PointLabel::kBuilding},    // in front of a wall
      {{12, 1, 3.05f}, 0.05f, PointLabel::kBuilding},      // on the roof
      {{14.3f, 1, 2}, 0.3f, PointLabel::kBuilding},        // beside the far wall
      {{12, 0.8f, 1.2f}, 0.8f, PointLabel::kBuilding},     // inside: 0.8 to the wall at y = 0
      {{14.3f, 2.4f, 3.0f}, 0.5f, PointLabel::kBuilding},  // off the roof's corner edge
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(testing::Message() << c.p.transpose());
    const ClosestTriangle r = sd.Query(c.p, 1.0f);
    ASSERT_NE(r.triangle, kNoTriangle);
    EXPECT_NEAR(r.distance, c.d, 1e-5);
    EXPECT_EQ(m.labels[r.triangle], static_cast<uint16_t>(c.label));
  }
  // Beyond the reach: nothing.
  const ClosestTriangle far = sd.Query({0, 0, 2.5f}, 1.0f);
  EXPECT_EQ(far.triangle, kNoTriangle);
  EXPECT_TRUE(std::isinf(far.distance));
  EXPECT_NEAR(sd.Query({0, 0, 2.5f}, 3.0f).distance, 2.5f, 1e-5);
  EXPECT_EQ(sd.Query({NAN, 0, 0}, 1.0f).triangle, kNoTriangle);
}

TEST(SurfaceDistance, BatchAgreesWithBruteForce) {
  const Mesh m = Scene();
  const SurfaceDistance sd(m.vertices, m.triangles);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> x(5, 20), y(-5, 8), z(-0.5f, 4.5f);
  std::vector<Eigen::Vector3f> pts(20000);
  for (auto& p : pts) p = Eigen::Vector3f(x(rng), y(rng), z(rng));
  std::vector<ClosestTriangle> out(pts.size());
  sd.Query(pts, 1.0f, out);
  for (size_t i = 0; i < pts.size(); ++i) {
    float best = INFINITY;
    for (const auto& t : m.triangles)
      best = std::min(best, (ClosestPointOnTriangle(pts[i], m.vertices[t[0]], m.vertices[t[1]],
                                                    m.vertices[t[2]]) -
                             pts[i])
                                .norm());
    if (best <= 1.0f) {
      ASSERT_NE(out[i].triangle, kNoTriangle) << i;
      ASSERT_NEAR(out[i].distance, best, 1e-5) << i;
    } else {
      ASSERT_EQ(out[i].triangle, kNoTriangle) << i;
    }
  }
  std::vector<ClosestTriangle> wrong(3);
  EXPECT_THROW(sd.Query(pts, 1.0f, wrong), std::invalid_argument);
}

TEST(SurfaceDistance, BadTriangleIndexAndEmptyMesh) {
  const std::vector<Eigen::Vector3f> v{{0, 0, 0}, {1, 0, 0}};
  const std::vector<std::array<uint32_t, 3>> t{{0, 1, 2}};
  EXPECT_THROW(SurfaceDistance(v, t), std::invalid_argument);
  const SurfaceDistance empty(v, {});
  EXPECT_EQ(empty.Query({0, 0, 0}, 1.f).triangle, kNoTriangle);
}

TEST(SurfaceEval, SummaryOfKnownDistances) {
  // Four ground points at 0, 0.04, 0.08, 0.5 m, one building point at 0.02 m, one point
  // off-surface and one non-finite point.
  std::vector<ClosestTriangle> c = {{0.f, 0},   {0.04f, 1}, {0.08f, 0}, {0.5f, 1},
                                    {0.02f, 2}, {},         {}};
  const std::vector<uint16_t> labels{1, 1, 3};
  SurfaceEvalConfig config;
  EXPECT_EQ(Validate(config), "");
  const SurfaceEvalResult r = SummariseSurfaceDistances(c, labels, 1, config);
  EXPECT_EQ(r.points, 7u);
  EXPECT_EQ(r.non_finite, 1u);
  EXPECT_EQ(r.on_surface, 5u);
  EXPECT_EQ(r.off_surface, 1u);
  EXPECT_NEAR(r.off_surface_share, 1.0 / 6, 1e-12);
  EXPECT_NEAR(r.distance.max, 0.5, 1e-7);
  EXPECT_NEAR(r.distance.median, 0.04, 1e-7);
  ASSERT_EQ(r.within.size(), 2u);
  EXPECT_NEAR(r.within[0].of_on_surface, 3.0 / 5, 1e-12);  // 0, 0.04, 0.02
  EXPECT_NEAR(r.within[1].of_on_surface, 4.0 / 5, 1e-12);
  EXPECT_NEAR(r.within[1].of_all, 4.0 / 6, 1e-12);
  ASSERT_EQ(r.per_class.size(), 2u);
  EXPECT_EQ(r.per_class[0].name, "ground");
  EXPECT_EQ(r.per_class[0].distance.count, 4u);
  EXPECT_EQ(r.per_class[1].name, "building");
  EXPECT_NEAR(r.per_class[1].distance.mean, 0.02, 1e-7);
  config.within = {2.f};
  EXPECT_NE(Validate(config).find("within[0] = 2"), std::string::npos);
}

}  // namespace
}  // namespace navgraph::mapping
