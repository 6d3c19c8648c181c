#pragma once

// Per-point ground truth in the decoder's order (docs/simulator.md, "Ground truth").
//
// The simulator knows the class and instance of every slot it fires; a graph sees the
// decoder's revolutions. To give each decoded point its truth without re-implementing
// the decoder's cuts, gates and order, the truth goes through the decoder itself: next
// to each packet, two twin packets with the same distances carry a 16-bit truth id in
// their intensity bytes (low byte, high byte), and three RevolutionAssemblers with the
// same configuration decode the three in step. The id indexes a table of the (class,
// instance) pairs seen so far.

#include <cstdint>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "navgraph/msgs/messages.hpp"
#include "sim/core/lidar.hpp"
#include "velodyne/hdl32e.hpp"

namespace navgraph::sim {

class LabeledRevolutions {
 public:
  // `assembler` and `decoder` must be those of the graph's velodyne.decoder for the
  // clouds to match point for point.
  LabeledRevolutions(const velodyne::AssemblerConfig& assembler,
                     const velodyne::DecoderConfig& decoder,
                     const velodyne::Calibration& calibration);

  // Adds a packet received at `receive_ns`; appends the labels of the revolutions it
  // completes (and, if `clouds` is given, the decoded revolutions themselves).
  void Add(const LidarPacket& packet, int64_t receive_ns, std::vector<msgs::PointLabels>* done,
           std::vector<velodyne::Revolution>* clouds = nullptr);

 private:
  uint16_t TruthId(uint16_t label, uint32_t instance);
  msgs::PointLabels Join(const velodyne::Revolution& real, const velodyne::Revolution& low,
                         const velodyne::Revolution& high) const;

  velodyne::RevolutionAssembler real_, low_, high_;
  std::map<std::pair<uint16_t, uint32_t>, uint16_t> ids_;
  std::vector<std::pair<uint16_t, uint32_t>> truth_;  // by id
  std::vector<velodyne::Revolution> real_done_, low_done_, high_done_;
};

}  // namespace navgraph::sim
