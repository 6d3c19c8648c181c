// velodyne.decoder: HDL-32E packets to one point cloud per revolution. The work is
// velodyne/hdl32e.cpp's RevolutionAssembler and calibration.cpp's laser table, which
// know nothing of the engine.

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "navgraph/engine/registry.hpp"
#include "velodyne/calibration.hpp"
#include "velodyne/hdl32e.hpp"
#include "velodyne/register.hpp"

namespace navgraph::velodyne {
namespace {

using engine::Between;

struct DecoderNodeConfig {
  std::string calibration;  // "" = built-in table
  double min_range = DecoderConfig{}.min_range;
  double max_range = DecoderConfig{}.max_range;
  double cut_azimuth = AssemblerConfig{}.cut_azimuth_deg;
  std::string frame_id = AssemblerConfig{}.frame_id;
  bool emit_partial = AssemblerConfig{}.emit_partial;
  double max_gap_s = AssemblerConfig{}.max_gap_s;
  DualReturns dual_returns = DecoderConfig{}.dual_returns;
  bool accept_unset_factory_bytes = DecoderConfig{}.accept_unset_factory_bytes;

  DecoderConfig Decoder() const {
    DecoderConfig d;
    d.min_range = min_range;
    d.max_range = max_range;
    d.dual_returns = dual_returns;
    d.accept_unset_factory_bytes = accept_unset_factory_bytes;
    return d;
  }
  AssemblerConfig Assembler() const {
    AssemblerConfig a;
    a.cut_azimuth_deg = cut_azimuth;
    a.emit_partial = emit_partial;
    a.max_gap_s = max_gap_s;
    a.frame_id = frame_id;
    return a;
  }
};

const engine::ConfigBinder<DecoderNodeConfig>& Binder() {
  static const engine::ConfigBinder<DecoderNodeConfig> binder = [] {
    engine::ConfigBinder<DecoderNodeConfig> b;
    b.Param("calibration", &DecoderNodeConfig::calibration, "",
            "Laser table: a Velodyne db.xml or ROS velodyne_pointcloud .yaml; \"\" = the "
            "built-in HDL-32E table")
        .Param("min_range", &DecoderNodeConfig::min_range, "m",
               "Returns nearer than this are dropped (the vehicle itself)", Between(0.0, 200.0))
        .Param("max_range", &DecoderNodeConfig::max_range, "m",
               "Returns farther than this are dropped", Between(0.0, 200.0))
        .Param("cut_azimuth", &DecoderNodeConfig::cut_azimuth, "deg",
               "A revolution ends where the azimuth crosses this angle (0 = straight ahead)",
               Between(0.0, 359.99))
        .Param("frame_id", &DecoderNodeConfig::frame_id, "", "Frame id of the clouds")
        .Param("emit_partial", &DecoderNodeConfig::emit_partial, "",
               "Also emit partial revolutions (the first, the last, around gaps); they carry "
               "no marker in the cloud, so leave false unless partial turns are wanted")
        .Param("max_gap_s", &DecoderNodeConfig::max_gap_s, "s",
               "A pause longer than this between packets ends the revolution as partial",
               Between(1e-4, 3600.0))
        .Choice("dual_returns", &DecoderNodeConfig::dual_returns,
                {{"both", DualReturns::kBoth},
                 {"strongest", DualReturns::kStrongest},
                 {"last", DualReturns::kLast}},
                "Dual-return packets (0x39): which returns become points")
        .Param("accept_unset_factory_bytes", &DecoderNodeConfig::accept_unset_factory_bytes, "",
               "Decode packets whose factory bytes are 0 (early firmware) as HDL-32E");
    return b;
  }();
  return binder;
}

// Port indices: the order of the inputs and outputs RegisterDecoderNode declares.
constexpr int kInPackets = 0;
constexpr int kOutCloud = 0;

// Serial: the assembler keeps the revolution in progress. Malformed and foreign
// packets are counted, never thrown: one bad datagram must not stop a robot's LIDAR.
class DecoderNode : public engine::Node {
 public:
  explicit DecoderNode(const DecoderNodeConfig& c)
      : assembler_(c.Assembler(), c.Decoder(), LoadCalibration(c.calibration)) {}

  void Process(engine::ProcessContext& ctx) override {
    const auto packet = ctx.Input<msgs::RawPacket>(kInPackets);
    done_.clear();
    assembler_.Add(packet->data, packet->header.stamp_ns, &done_);
    for (Revolution& r : done_) {
      ctx.Emit(kOutCloud, std::make_shared<msgs::PointCloud>(std::move(r.cloud)));
    }
  }

  void Close(engine::Emitter& out) override {
    if (auto r = assembler_.Flush())
      out.Emit(kOutCloud, std::make_shared<msgs::PointCloud>(std::move(r->cloud)));
    const DecoderStats& s = assembler_.stats();
    if (s.bad_size + s.foreign_model + s.bad_return_mode + s.bad_blocks + s.time_backwards +
            s.time_gaps >
        0) {
      std::fprintf(stderr, "[velodyne.decoder] warning: %s\n", s.ToString().c_str());
    }
  }

 private:
  RevolutionAssembler assembler_;
  std::vector<Revolution> done_;
};

}  // namespace

void RegisterDecoderNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "velodyne.decoder";
  t.summary = "HDL-32E packets to point clouds, one per revolution";
  t.description =
      "Decodes 1206-byte HDL-32E data packets (User's Manual App. B) with a laser table, "
      "gates ranges, and cuts a revolution where the azimuth crosses cut_azimuth. Points "
      "are in the sensor frame (x forward, y left, z up), ring 0 = lowest laser, time = "
      "firing time after the cloud's stamp (its first firing, sensor time). Partial "
      "revolutions are dropped unless emit_partial. Wrong-size, foreign-model and "
      "bad-flag packets are counted and reported at close, never thrown.";
  t.inputs = {engine::Port<msgs::RawPacket>("packets", "HDL-32E data packets")};
  t.outputs = {engine::Port<msgs::PointCloud>("cloud", "One cloud per revolution")};
  t.params = Binder().specs();
  t.check = [](const engine::ParamValues& v) -> std::string {
    const DecoderNodeConfig c = Binder().Build(v);
    std::string e = Validate(c.Decoder());
    const std::string a = Validate(c.Assembler());
    if (!a.empty()) e += (e.empty() ? "" : "\n") + a;
    if (!e.empty()) return e;
    try {
      LoadCalibration(c.calibration);
    } catch (const std::exception& ex) {
      return ex.what();
    }
    return "";
  };
  t.make_node = [](const engine::ParamValues& v) {
    return std::make_unique<DecoderNode>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::velodyne
