#pragma once

// `navgraph sim SCENARIO`: simulate a scenario into a log directory, or serve it live.

#include <atomic>
#include <string>
#include <vector>

#include "navgraph/cli/command.hpp"

namespace navgraph::cli {

struct SimArgs {
  std::string scenario;
  std::string out_dir = "out/sim";
  std::vector<std::string> sets;  // NAME=VALUE scenario variables
  bool live = false;
  double rate = 1.0;
  double duration = -1.0;  // < 0: the scenario's
  bool no_pcap = false;
  bool no_png = false;
  std::string compression = "zstd";
  std::string lidar_url = "udp://127.0.0.1:2368";
  std::string wheel_url = "udp://127.0.0.1:5601";
  std::string gyro_url = "udp://127.0.0.1:5602";
  std::string gnss_listen = "tcp-listen://127.0.0.1:5017";
  std::string command_url;
  bool quiet = false;
};

// Exit codes as the CLI's: 0 ok, 1 failed, 2 usage/scenario errors, 4 output failed,
// 130 interrupted (the outputs are complete up to the stop).
int RunSim(const SimArgs& args, const std::atomic<bool>* stop);

// The `sim` verb (registered by the domain).
cli::CommandSpec SimCommand();

}  // namespace navgraph::cli
