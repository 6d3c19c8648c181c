#include "sim/core/ground_truth.hpp"

#include <stdexcept>

namespace navgraph::sim {

LabeledRevolutions::LabeledRevolutions(const velodyne::AssemblerConfig& assembler,
                                       const velodyne::DecoderConfig& decoder,
                                       const velodyne::Calibration& calibration)
    : real_(assembler, decoder, calibration),
      low_(assembler, decoder, calibration),
      high_(assembler, decoder, calibration) {
  truth_.push_back({0, 0});  // id 0: no truth (never used by a return)
}

uint16_t LabeledRevolutions::TruthId(uint16_t label, uint32_t instance) {
  const auto key = std::make_pair(label, instance);
  if (auto it = ids_.find(key); it != ids_.end()) return it->second;
  if (truth_.size() > 0xFFFF)
    throw std::runtime_error("sim ground truth: more than 65535 (class, instance) pairs");
  const auto id = static_cast<uint16_t>(truth_.size());
  truth_.push_back(key);
  ids_.emplace(key, id);
  return id;
}

void LabeledRevolutions::Add(const LidarPacket& packet, int64_t receive_ns,
                             std::vector<msgs::PointLabels>* done,
                             std::vector<velodyne::Revolution>* clouds) {
  std::array<uint8_t, velodyne::kPacketBytes> low = packet.data, high = packet.data;
  for (int slot = 0; slot < kSlotsPerPacket; ++slot) {
    const uint16_t id =
        packet.label[slot] == 0 ? 0 : TruthId(packet.label[slot], packet.instance[slot]);
    const size_t at =
        static_cast<size_t>(slot / 32) * velodyne::kBlockBytes + 4 + (slot % 32) * 3 + 2;
    low[at] = static_cast<uint8_t>(id & 0xFF);
    high[at] = static_cast<uint8_t>(id >> 8);
  }
  real_done_.clear();
  low_done_.clear();
  high_done_.clear();
  real_.Add(packet.data, receive_ns, &real_done_);
  low_.Add(low, receive_ns, &low_done_);
  high_.Add(high, receive_ns, &high_done_);
  if (real_done_.size() != low_done_.size() || real_done_.size() != high_done_.size())
    throw std::logic_error("sim ground truth: the twin decoders fell out of step");
  for (size_t i = 0; i < real_done_.size(); ++i) {
    done->push_back(Join(real_done_[i], low_done_[i], high_done_[i]));
    if (clouds) clouds->push_back(std::move(real_done_[i]));
  }
}

msgs::PointLabels LabeledRevolutions::Join(const velodyne::Revolution& real,
                                           const velodyne::Revolution& low,
                                           const velodyne::Revolution& high) const {
  const auto& points = real.cloud.points;
  if (points.size() != low.cloud.points.size() || points.size() != high.cloud.points.size())
    throw std::logic_error("sim ground truth: twin revolutions differ in size");
  msgs::PointLabels out;
  out.header = real.cloud.header;
  out.labels.resize(points.size());
  out.instances.resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const auto id = static_cast<size_t>(low.cloud.points[i].intensity) |
                    static_cast<size_t>(high.cloud.points[i].intensity) << 8;
    const auto& [label, instance] = truth_.at(id);
    out.labels[i] = label;
    out.instances[i] = instance;
  }
  return out;
}

}  // namespace navgraph::sim
