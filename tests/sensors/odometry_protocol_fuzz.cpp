// Fuzz target: any byte stream cut into lines and fed to the wheel and IMU decoders
// (counter width from the first byte) must give samples or issues, never a crash, a
// sanitizer report (signed overflow included) or an exception.

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "odometry/decoders.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  navgraph::odometry::WheelConfig config;
  config.counter_bits = 2 + data[0] % 63;
  navgraph::odometry::WheelDecoder wheels(config);
  navgraph::odometry::ImuDecoder imu;
  std::vector<navgraph::msgs::WheelOdometry> odom;
  std::vector<navgraph::msgs::Imu> samples;
  std::string_view rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  uint64_t line = 0;
  while (!rest.empty()) {
    const size_t nl = rest.find('\n');
    const std::string_view text = rest.substr(0, nl);
    ++line;
    wheels.Feed(text, line, 0, odom);
    imu.Feed(text, line, 0, samples);
    if (nl == std::string_view::npos) break;
    rest.remove_prefix(nl + 1);
  }
  return 0;
}
