#pragma once

// How each message type is written to and read from an MCAP log (docs/formats.md,
// "Message encodings in MCAP"). Sensor streams are stored losslessly (a RawPacket holds
// the datagram byte for byte); derived messages use Foxglove's well-known schemas
// (foxglove.PointCloud, foxglove.Grid, foxglove.PoseInFrame, ...) in JSON so the log
// opens in Foxglove, with the few fields Foxglove has no place for added beside them so
// that a replay gets back exactly the message that was sent.
//
// The header maps as: stamp_ns -> the payload's timestamp and the MCAP log/publish
// time; frame_id -> the payload; seq -> the MCAP message sequence (32 bits).

#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "navgraph/engine/node.hpp"

namespace navgraph::log {

// A payload that does not decode as its schema says; what() says what is wrong.
class DecodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class MessageCodec {
 public:
  virtual ~MessageCodec() = default;
  virtual const engine::MessageType& type() const = 0;
  virtual std::string_view schema_name() const = 0;      // e.g. "foxglove.PointCloud"
  virtual std::string_view schema_encoding() const = 0;  // "jsonschema", or our own
  virtual std::string schema_data() const = 0;
  virtual std::string_view message_encoding() const = 0;  // "json", or our own
  // `message` must be of type(); appends to `out`.
  virtual void Encode(const msgs::Message& message, std::vector<uint8_t>& out) const = 0;
  // Throws DecodeError. header.seq is left 0 (it travels as the MCAP sequence).
  virtual std::shared_ptr<msgs::Message> Decode(std::span<const uint8_t> data) const = 0;
};

// The codec of a message type; null if the type cannot be logged.
const MessageCodec* FindCodec(const engine::MessageType& type);
// The codec that reads a channel of this schema name and message encoding; null if none.
const MessageCodec* FindCodec(std::string_view schema_name, std::string_view message_encoding);
std::vector<const MessageCodec*> AllCodecs();

}  // namespace navgraph::log
