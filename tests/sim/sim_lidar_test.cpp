// The simulated HDL-32E against geometry with known answers: a flat ground and a wall.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "net/pcap_file.hpp"
#include "sim/core/ground_truth.hpp"
#include "sim/core/lidar.hpp"
#include "sim/core/raycast.hpp"
#include "sim/mesh/mesh_builder.hpp"
#include "sim/world/procedural_city.hpp"
#include "velodyne/hdl32e.hpp"

namespace navgraph::sim {
namespace {

constexpr uint16_t kGround = 1, kWall = 3;

WorldMesh GroundAndWall(double wall_x) {
  WorldMesh m;
  const float s = 200.f;
  m.AddTriangle({-s, -s, 0}, {s, -s, 0}, {s, s, 0}, kGround, 7, Material::kPaving);
  m.AddTriangle({-s, -s, 0}, {s, s, 0}, {-s, s, 0}, kGround, 7, Material::kPaving);
  const auto x = static_cast<float>(wall_x);
  // A wall at x = wall_x across y in [-50, 50], 30 m high, facing -x.
  m.AddTriangle({x, -50, 0}, {x, 50, 30}, {x, 50, 0}, kWall, 9, Material::kFacade);
  m.AddTriangle({x, -50, 0}, {x, -50, 30}, {x, 50, 30}, kWall, 9, Material::kFacade);
  return m;
}

LidarConfig Noiseless() {
  LidarConfig c;
  c.range_noise = 0.0;
  c.intensity_noise = 0.0;
  c.detection_s50 = 0.0;  // every echo detected
  c.mount = {0, 0, 1.5};
  return c;
}

Eigen::Isometry3d Fixed(double, double height) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(0, 0, height);
  return t;
}

TEST(SimLidar, FlatGroundAndWallGiveTheRangesEachLaserMustSee) {
  const double wall = 12.0, height = 1.5;
  RayCaster caster(GroundAndWall(wall));
  Hdl32eSim lidar(Noiseless(), 0);
  velodyne::PacketDecoder decoder({.min_range = 0.5, .max_range = 130.0});
  const auto& calib = lidar.calibration();
  int checked_ground = 0, checked_wall = 0;
  // One revolution: 181 packets.
  for (int p = 0; p < 181; ++p) {
    LidarPacket packet;
    lidar.Next(
        caster, [&](double t) { return Fixed(t, height); }, &packet);
    std::vector<msgs::Point> points;
    velodyne::DecodedPacket info;
    ASSERT_EQ(decoder.Decode(packet.data, &points, &info),
              velodyne::DecodedPacket::Status::kDecoded);
    ASSERT_EQ(static_cast<int>(points.size()), packet.returns);
    size_t k = 0;
    for (int slot = 0; slot < kSlotsPerPacket; ++slot) {
      if (packet.label[slot] == 0) continue;
      const int laser = slot % 32;
      const msgs::Point& q = points[k++];
      ASSERT_EQ(q.ring, calib.ring[laser]);
      const double e = calib.lasers[laser].vertical_deg * M_PI / 180.0;
      const double range = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
      const double azimuth = std::atan2(-q.y, q.x);  // clockwise
      if (packet.label[slot] == kGround) {
        ASSERT_LT(e, 0.0);
        EXPECT_NEAR(q.z, -height, 0.002);
        EXPECT_NEAR(range, height / std::sin(-e), 0.002 + 1e-4 * range);
        EXPECT_EQ(packet.instance[slot], 7u);
        ++checked_ground;
      } else {
        ASSERT_EQ(packet.label[slot], kWall);
        EXPECT_NEAR(q.x, wall, 0.003);
        // Along the beam: the wall at x = wall seen at this azimuth and elevation.
        EXPECT_NEAR(range, wall / (std::cos(e) * std::cos(azimuth)), 0.003 + 1e-4 * range);
        EXPECT_EQ(packet.instance[slot], 9u);
        ++checked_wall;
      }
    }
  }
  // The upper lasers see the wall ahead (and nothing behind), the lower ones the ground.
  EXPECT_GT(checked_ground, 40000);
  EXPECT_GT(checked_wall, 1000);
}

TEST(SimLidar, PacketsHaveTheRealTimingAndRate) {
  RayCaster caster(GroundAndWall(20.0));
  const int64_t epoch = int64_t{1'780'000'000} * 1'000'000'000;  // a whole second
  Hdl32eSim lidar(Noiseless(), epoch);
  LidarPacket a, b;
  lidar.Next(
      caster, [&](double t) { return Fixed(t, 1.5); }, &a);
  lidar.Next(
      caster, [&](double t) { return Fixed(t, 1.5); }, &b);
  // 12 firing cycles of 46.08 µs per packet: 1808.4 packets/s.
  EXPECT_NEAR(b.first_firing - a.first_firing, 12 * 46.08e-6, 1e-12);
  EXPECT_NEAR(1.0 / (b.first_firing - a.first_firing), 1808.4, 0.1);
  // The stamp is the last firing (App. E): 542.592 µs after the first, past the hour.
  EXPECT_NEAR(a.last_firing - a.first_firing, 542.592e-6, 1e-12);
  const uint32_t stamp = a.data[1200] | a.data[1201] << 8 | a.data[1202] << 16 |
                         static_cast<uint32_t>(a.data[1203]) << 24;
  const int64_t past_hour_ns =
      (epoch + static_cast<int64_t>(a.last_firing * 1e9)) % (int64_t{3600} * 1'000'000'000);
  EXPECT_EQ(stamp, static_cast<uint32_t>(past_hour_ns / 1000));
  EXPECT_EQ(a.data[1204], 0x37);  // strongest return
  EXPECT_EQ(a.data[1205], 0x21);  // HDL-32E
  // Blocks: FF EE then the azimuth, 16–17 counts (0.166°) apart at 10 Hz.
  for (int block = 0; block < 12; ++block) {
    EXPECT_EQ(a.data[block * 100], 0xFF);
    EXPECT_EQ(a.data[block * 100 + 1], 0xEE);
  }
  const int az0 = a.data[2] | a.data[3] << 8, az1 = a.data[102] | a.data[103] << 8;
  EXPECT_GE(az1 - az0, 16);
  EXPECT_LE(az1 - az0, 17);
}

TEST(SimLidar, RangeNoiseIsSeededWithTheConfiguredSigma) {
  RayCaster caster(GroundAndWall(12.0));
  LidarConfig config;
  config.mount = {0, 0, 1.5};
  Hdl32eSim a(config, 0), b(config, 0);
  config.seed = 2;
  Hdl32eSim c(config, 0);
  velodyne::PacketDecoder decoder({.min_range = 0.5, .max_range = 130.0});
  double sum = 0, sum2 = 0;
  int n = 0;
  bool differs = false;
  auto pose = [&](double t) { return Fixed(t, 1.5); };
  for (int p = 0; p < 362; ++p) {
    LidarPacket pa, pb, pc;
    a.Next(caster, pose, &pa);
    b.Next(caster, pose, &pb);
    c.Next(caster, pose, &pc);
    ASSERT_EQ(pa.data, pb.data);  // same seed, same bytes
    differs |= pa.data != pc.data;
    std::vector<msgs::Point> points;
    velodyne::DecodedPacket info;
    decoder.Decode(pa.data, &points, &info);
    size_t k = 0;
    for (int slot = 0; slot < kSlotsPerPacket; ++slot) {
      if (pa.label[slot] == 0) continue;
      const msgs::Point& q = points[k++];
      if (pa.label[slot] != kWall) continue;
      // The error along the beam: the measured range minus the range to the wall plane.
      const double range = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
      const double error = range * (1.0 - 12.0 / q.x);
      sum += error;
      sum2 += error * error;
      ++n;
    }
  }
  EXPECT_TRUE(differs);
  ASSERT_GT(n, 2000);
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.002);
  EXPECT_NEAR(sigma, config.range_noise, 0.002);
}

TEST(SimLidar, DarkFarGrazingSurfacesDropOut) {
  // The ground alone, asphalt: the lowest laser (-30.67°, 2.5 m) always returns, the
  // grazing ones far away (-1.33°, 64 m) mostly do not.
  WorldMesh m;
  const float s = 500.f;
  m.AddTriangle({-s, -s, 0}, {s, -s, 0}, {s, s, 0}, kGround, 1, Material::kAsphalt);
  m.AddTriangle({-s, -s, 0}, {s, s, 0}, {-s, s, 0}, kGround, 1, Material::kAsphalt);
  RayCaster caster(m);
  LidarConfig config;
  config.mount = {0, 0, 1.5};
  Hdl32eSim lidar(config, 0);
  const auto& calib = lidar.calibration();
  int lowest = -1, grazing = -1;
  for (int j = 0; j < 32; ++j) {
    if (calib.ring[j] == 0) lowest = j;
    if (calib.ring[j] == 22) grazing = j;  // -1.33°
  }
  ASSERT_NEAR(calib.lasers[grazing].vertical_deg, -1.33, 0.01);
  int lowest_returns = 0, grazing_returns = 0, firings = 0;
  for (int p = 0; p < 181; ++p) {
    LidarPacket packet;
    lidar.Next(
        caster, [&](double t) { return Fixed(t, 1.5); }, &packet);
    for (int block = 0; block < 12; ++block) {
      lowest_returns += packet.label[block * 32 + lowest] != 0;
      grazing_returns += packet.label[block * 32 + grazing] != 0;
      ++firings;
    }
  }
  EXPECT_GT(lowest_returns, 0.95 * firings);
  EXPECT_LT(grazing_returns, 0.2 * firings);
}

TEST(SimGroundTruth, LabelsFollowTheDecodersPointsAndAgreeWithGeometry) {
  const double wall = 15.0, height = 1.5;
  RayCaster caster(GroundAndWall(wall));
  LidarConfig config;
  config.mount = {0, 0, height};
  Hdl32eSim lidar(config, int64_t{1'780'000'000} * 1'000'000'000);
  const velodyne::AssemblerConfig assembler;
  const velodyne::DecoderConfig decoder;
  LabeledRevolutions truth(assembler, decoder, lidar.calibration());
  velodyne::RevolutionAssembler plain(assembler, decoder, lidar.calibration());
  std::vector<msgs::PointLabels> labels;
  std::vector<velodyne::Revolution> twins, clouds;
  for (int p = 0; p < 181 * 3 + 10; ++p) {
    LidarPacket packet;
    lidar.Next(
        caster, [&](double t) { return Fixed(t, height); }, &packet);
    const int64_t receive = int64_t{1'780'000'000} * 1'000'000'000 +
                            static_cast<int64_t>(packet.last_firing * 1e9) + 100'000;
    truth.Add(packet, receive, &labels, &twins);
    plain.Add(packet.data, receive, &clouds);
  }
  ASSERT_EQ(labels.size(), clouds.size());
  ASSERT_EQ(twins.size(), clouds.size());
  ASSERT_GE(labels.size(), 2u);  // the first revolution is partial (dropped)
  for (size_t r = 0; r < labels.size(); ++r) {
    const auto& l = labels[r];
    const auto& b = clouds[r].cloud;
    // The labels pair with the plain decoder's cloud: same stamp, same count.
    ASSERT_EQ(l.header.stamp_ns, b.header.stamp_ns);
    ASSERT_EQ(l.labels.size(), b.points.size());
    ASSERT_EQ(l.instances.size(), b.points.size());
    ASSERT_EQ(twins[r].cloud.points.size(), b.points.size());
    int ground = 0, walls = 0;
    for (size_t i = 0; i < b.points.size(); ++i) {
      const msgs::Point& p = b.points[i];
      ASSERT_EQ(twins[r].cloud.points[i].x, p.x);
      if (l.labels[i] == kGround) {
        EXPECT_NEAR(p.z, -height, 0.1);
        EXPECT_EQ(l.instances[i], 7u);
        ++ground;
      } else {
        ASSERT_EQ(l.labels[i], kWall);
        EXPECT_NEAR(p.x, wall, 0.1);
        EXPECT_EQ(l.instances[i], 9u);
        ++walls;
      }
    }
    EXPECT_GT(ground, 10000);
    EXPECT_GT(walls, 1000);
  }
}

TEST(SimRayCaster, FindsTheGroundUnderEveryRayOfACity) {
  // Rays straight down on a grid of 0.1 m — on the ground cells' shared edges and
  // corners (0.2 m cells) as well as between them: none may slip through.
  CityConfig city;
  city.blocks_x = 2;
  city.blocks_y = 2;
  const WorldDescription world = GenerateCity(city);
  RayCaster caster(BuildWorldMesh(world));
  std::vector<Eigen::Vector3f> origins, directions;
  size_t misses = 0, rays = 0;
  for (double y = world.min.y() + 0.1; y < world.max.y() - 0.1; y += 0.1) {
    origins.clear();
    for (double x = world.min.x() + 0.1; x < world.max.x() - 0.1; x += 0.1)
      origins.emplace_back(static_cast<float>(x), static_cast<float>(y), 200.f);
    directions.assign(origins.size(), Eigen::Vector3f(0, 0, -1));
    std::vector<Hit> hits(origins.size());
    caster.Cast(origins, directions, 300.f, hits);
    for (const Hit& h : hits) misses += !h.hit;
    rays += hits.size();
  }
  EXPECT_GT(rays, 1'000'000u);
  EXPECT_EQ(misses, 0u);
}

TEST(SimRayCaster, MovingPartsAreHitWithTheirLabelAndNormal) {
  WorldMesh ground;
  ground.AddTriangle({-50, -50, 0}, {50, -50, 0}, {50, 50, 0}, kGround, 1, Material::kAsphalt);
  ground.AddTriangle({-50, -50, 0}, {50, 50, 0}, {-50, 50, 0}, kGround, 1, Material::kAsphalt);
  RayCaster caster(ground);
  BodyPart torso;
  torso.shape = Shape::kBox;
  // A 0.4 × 0.3 × 0.6 box centred at (5, 0, 1.2).
  torso.transform.leftCols<3>() = Eigen::Vector3f(0.4f, 0.3f, 0.6f).asDiagonal();
  torso.transform.col(3) = Eigen::Vector3f(5, 0, 1.2f);
  torso.label = 7;
  torso.instance = kDynamicInstanceBase + 3;
  caster.SetDynamic(std::span<const BodyPart>(&torso, 1));
  const Hit h = caster.Cast({0, 0, 1.2f}, {1, 0, 0}, 100.f);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.distance, 4.8f, 1e-4);
  EXPECT_EQ(h.label, 7);
  EXPECT_EQ(h.instance, kDynamicInstanceBase + 3);
  EXPECT_NEAR(h.normal.x(), -1.f, 1e-5);
  // Moved away: the ray reaches the ground behind instead.
  torso.transform.col(3) = Eigen::Vector3f(5, 3, 1.2f);
  caster.SetDynamic(std::span<const BodyPart>(&torso, 1));
  EXPECT_FALSE(caster.Cast({0, 0, 1.2f}, {1, 0, 0}, 100.f).hit);
  const Hit g = caster.Cast({0, 0, 1.2f}, Eigen::Vector3f(1, 0, -1).normalized(), 100.f);
  ASSERT_TRUE(g.hit);
  EXPECT_EQ(g.label, kGround);
  EXPECT_NEAR(g.distance, 1.2f * std::sqrt(2.f), 1e-4);
  caster.SetDynamic({});
  EXPECT_EQ(caster.dynamic_parts(), 0u);
}

TEST(SimLidar, TheBuiltInTableIsTheSharedHdl32eCalibration) {
  // The simulator fires the built-in table; the data's 32db.yaml is the same sensor.
  const velodyne::Calibration built_in = velodyne::Hdl32eCalibration();
  const velodyne::Calibration file =
      velodyne::LoadCalibration(NAVGRAPH_DATA_DIR "/hdl32e/32db.yaml");
  for (int j = 0; j < 32; ++j) {
    EXPECT_NEAR(built_in.lasers[j].vertical_deg, file.lasers[j].vertical_deg, 0.005) << j;
    EXPECT_EQ(built_in.ring[j], file.ring[j]);
  }
  LidarConfig config;
  config.calibration = NAVGRAPH_DATA_DIR "/hdl32e/32db.yaml";
  EXPECT_NEAR(Hdl32eSim(config, 0).calibration().lasers[1].vertical_deg, -9.33, 0.005);
}

TEST(SimLidar, PacketsHaveTheRealCapturesLayout) {
  // The real HDL-32E capture next to a simulated packet: same size, block flags at the
  // same offsets, the same factory bytes, azimuths advancing by the same step per block
  // at the same rotation rate; the real decoder takes both.
  net::PcapReaderConfig rc;
  rc.destination_port = 2368;
  const auto real =
      net::ReadUdpDatagrams(NAVGRAPH_DATA_DIR "/hdl32e/sample_velodyne_hdl32.pcap", rc);
  ASSERT_GE(real.size(), 2u);
  const auto& r = real[1].payload;
  ASSERT_EQ(r.size(), velodyne::kPacketBytes);
  // The capture's rotation rate, from the azimuth step between its first two packets.
  const auto azimuth = [](const auto& p, int block) {
    return p[block * 100 + 2] | p[block * 100 + 3] << 8;
  };
  const int step = (azimuth(real[1].payload, 0) - azimuth(real[0].payload, 0) + 36000) % 36000;
  const double hz = step / 100.0 / 360.0 / (12 * 46.08e-6);
  ASSERT_GT(hz, 5.0);
  ASSERT_LT(hz, 20.0);
  RayCaster caster(GroundAndWall(20.0));
  LidarConfig config = Noiseless();
  config.rotation_hz = hz;
  Hdl32eSim lidar(config, 0);
  LidarPacket a, b;
  lidar.Next(
      caster, [](double t) { return Fixed(t, 1.5); }, &a);
  lidar.Next(
      caster, [](double t) { return Fixed(t, 1.5); }, &b);
  EXPECT_EQ(a.data.size(), r.size());
  for (int block = 0; block < 12; ++block) {
    EXPECT_EQ(a.data[block * 100], r[block * 100]);
    EXPECT_EQ(a.data[block * 100 + 1], r[block * 100 + 1]);
  }
  EXPECT_EQ(a.data[1204], r[1204]);  // return mode
  EXPECT_EQ(a.data[1205], r[1205]);  // product id
  const int sim_step = (azimuth(b.data, 0) - azimuth(a.data, 0) + 36000) % 36000;
  EXPECT_NEAR(sim_step, step, 2);
  for (int block = 1; block < 12; ++block) {
    const int dr = (azimuth(r, block) - azimuth(r, block - 1) + 36000) % 36000;
    const int ds = (azimuth(a.data, block) - azimuth(a.data, block - 1) + 36000) % 36000;
    EXPECT_NEAR(ds, dr, 2) << block;
  }
  velodyne::PacketDecoder decoder;
  std::vector<msgs::Point> points;
  velodyne::DecodedPacket info;
  EXPECT_EQ(decoder.Decode(r, &points, &info), velodyne::DecodedPacket::Status::kDecoded);
  EXPECT_EQ(decoder.Decode(a.data, &points, &info), velodyne::DecodedPacket::Status::kDecoded);
  EXPECT_EQ(decoder.stats().bad_blocks, 0u);
}

}  // namespace
}  // namespace navgraph::sim
