#include "sim_command.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>

#include "sim/core/scenario.hpp"
#include "sim/tools/live_server.hpp"
#include "sim/tools/log_writer.hpp"

namespace navgraph::cli {
namespace {

// Progress on stderr every few seconds of wall time.
class Progress final : public sim::SimSink {
 public:
  Progress(sim::SimSink& inner, const sim::Simulator& s, bool quiet)
      : inner_(inner),
        sim_(s),
        quiet_(quiet),
        start_(std::chrono::steady_clock::now()),
        last_(start_) {}
  void OnLidar(const sim::LidarPacket& p, int64_t stamp) override {
    inner_.OnLidar(p, stamp);
    if (quiet_ || ++count_ % 1808 != 0) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::seconds(2)) return;
    last_ = now;
    const double wall = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "\rsim: t %7.1f s  driven %6.0f m  packets %8llu  %5.1fx real time ",
                 sim_.time(), sim_.robot().distance, static_cast<unsigned long long>(count_),
                 sim_.time() / wall);
  }
  void OnWheel(std::string_view l, int64_t s) override { inner_.OnWheel(l, s); }
  void OnGyro(std::string_view l, int64_t s) override { inner_.OnGyro(l, s); }
  void OnGnss(std::span<const std::string> l, int64_t s) override { inner_.OnGnss(l, s); }
  void OnTruth(const sim::RobotState& r, const Eigen::Isometry3d& p, int64_t s) override {
    inner_.OnTruth(r, p, s);
  }
  void OnActors(std::span<const sim::ActorState> a, int64_t s) override { inner_.OnActors(a, s); }
  void Done() const {
    if (!quiet_ && count_ >= 1808) std::fprintf(stderr, "\n");
  }

 private:
  sim::SimSink& inner_;
  const sim::Simulator& sim_;
  bool quiet_;
  std::chrono::steady_clock::time_point start_, last_;
  uint64_t count_ = 0;
};

}  // namespace

int RunSim(const SimArgs& args, const std::atomic<bool>* stop) {
  std::map<std::string, std::string> vars;
  for (const auto& s : args.sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::cerr << "navgraph sim: --set " << s << ": expected NAME=VALUE\n";
      return 2;
    }
    vars[s.substr(0, eq)] = s.substr(eq + 1);
  }
  vars.emplace("out", args.out_dir);
  sim::Scenario scenario;
  try {
    scenario = sim::LoadScenario(args.scenario, vars);
    if (args.duration >= 0) scenario.duration = args.duration;
    // Live, the sensors stamp with the host's clock as the robot's do (the HDL-32E's
    // clock set from the GNSS PPS): the scenario starts now.
    if (args.live)
      scenario.start_time_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count();
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  std::unique_ptr<sim::Simulator> simulator;
  try {
    if (!args.quiet) std::fprintf(stderr, "sim: building %s ...\n", scenario.name.c_str());
    simulator = std::make_unique<sim::Simulator>(scenario);
  } catch (const std::exception& e) {
    std::cerr << "navgraph sim: " << e.what() << "\n";
    return 2;
  }
  const auto& world = simulator->world();
  if (!args.quiet) {
    double length = 0;
    for (size_t i = 1; i < simulator->route().size(); ++i)
      length += (simulator->route()[i] - simulator->route()[i - 1]).norm();
    std::fprintf(stderr,
                 "sim: %s: %zu buildings, %zu roads, %zu props, %zu triangles; route %.0f m; "
                 "built in %.1f s\n",
                 world.name.c_str(), world.buildings.size(), world.roads.size(), world.props.size(),
                 simulator->mesh().size(), length, simulator->stats().setup_seconds);
  }
  const auto start = std::chrono::steady_clock::now();
  try {
    if (args.live) {
      sim::LiveOptions lo;
      lo.lidar_url = args.lidar_url;
      lo.wheel_url = args.wheel_url;
      lo.gyro_url = args.gyro_url;
      lo.gnss_listen = args.gnss_listen;
      lo.command_url = args.command_url;
      lo.rate = args.rate;
      sim::LiveServer server(*simulator, lo);
      if (!args.quiet)
        std::fprintf(stderr, "sim: live: LIDAR -> %s, wheels -> %s, gyro -> %s, GNSS on %s\n",
                     lo.lidar_url.c_str(), lo.wheel_url.c_str(), lo.gyro_url.c_str(),
                     lo.gnss_listen.empty() ? "(off)" : lo.gnss_listen.c_str());
      server.Run(stop);
      const auto& s = server.stats();
      if (!args.quiet)
        std::fprintf(stderr,
                     "sim: live: %.1f s simulated: %llu packets, %llu wheel, %llu gyro, %llu "
                     "NMEA lines (%llu GNSS clients), %llu commands; worst lag %.1f ms\n",
                     simulator->time(), static_cast<unsigned long long>(s.packets),
                     static_cast<unsigned long long>(s.wheel_lines),
                     static_cast<unsigned long long>(s.gyro_lines),
                     static_cast<unsigned long long>(s.gnss_lines),
                     static_cast<unsigned long long>(s.gnss_clients),
                     static_cast<unsigned long long>(s.commands), s.max_lag_s * 1e3);
    } else {
      sim::LogWriterOptions wo;
      wo.directory = args.out_dir;
      wo.pcap = !args.no_pcap;
      wo.png = !args.no_png;
      wo.compression = args.compression;
      sim::LogWriter writer(*simulator, wo);
      Progress progress(writer, *simulator, args.quiet);
      while (!(stop && stop->load()) && simulator->RunUntil(simulator->time() + 0.1, progress)) {
      }
      progress.Done();
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      writer.Finish(wall);
      const auto& c = writer.counts();
      if (!args.quiet) {
        std::fprintf(stderr,
                     "sim: %.1f s simulated in %.1f s (%.1fx real time): %llu packets, %llu "
                     "labelled revolutions, %llu odometry, %llu gyro, %llu GNSS fixes\n",
                     simulator->time(), wall, simulator->time() / wall,
                     static_cast<unsigned long long>(c.packets),
                     static_cast<unsigned long long>(c.revolutions),
                     static_cast<unsigned long long>(c.odometry),
                     static_cast<unsigned long long>(c.imu),
                     static_cast<unsigned long long>(c.fixes));
        std::fprintf(stderr, "sim: wrote %s/{sensors.mcap,%s%s summary.json, ground_truth/}\n",
                     args.out_dir.c_str(), args.no_pcap ? "" : " lidar.pcap,",
                     args.no_png ? "" : " world.png,");
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "navgraph sim: " << e.what() << "\n";
    return 4;
  }
  return stop && stop->load() ? 130 : 0;
}

namespace {

cli::CommandAction SetupSim(CLI::App& cmd) {
  auto args = std::make_shared<SimArgs>();
  cmd.add_option("scenario", args->scenario, "Scenario YAML file (graphs/scenarios/)")->required();
  cmd.add_option("--out", args->out_dir, "Output directory (default: out/sim)");
  cmd.add_option("--set", args->sets, "Set a scenario variable: NAME=VALUE (repeatable)");
  cmd.add_flag("--live", args->live,
               "Serve the sensors at real time over the network instead of writing a log");
  cmd.add_option("--rate", args->rate, "--live: K times real time (default 1)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--duration", args->duration,
                 "Simulate S seconds (default: the scenario's; 0 = to the route's end)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_flag("--no-pcap", args->no_pcap, "Do not write lidar.pcap");
  cmd.add_flag("--no-png", args->no_png, "Do not draw world.png");
  cmd.add_option("--compression", args->compression, "Log compression: zstd (default), lz4, none")
      ->check(CLI::IsMember({"none", "zstd", "lz4"}));
  cmd.add_option("--lidar-url", args->lidar_url, "--live: HDL-32E packets to (udp://ADDR:PORT)");
  cmd.add_option("--wheel-url", args->wheel_url, "--live: $ODOM lines to (udp://ADDR:PORT)");
  cmd.add_option("--gyro-url", args->gyro_url, "--live: $GYRO lines to (udp://ADDR:PORT)");
  cmd.add_option("--gnss-listen", args->gnss_listen,
                 "--live: serve NMEA on (tcp-listen://ADDR:PORT; \"\" = off)");
  cmd.add_option("--command-url", args->command_url,
                 "--live: accept a planner's $CMD lines on (udp://ADDR:PORT)");
  cmd.add_flag("-q,--quiet", args->quiet, "No progress and no summary");

  return [args](const cli::CommandContext& context) {
    InstallStopHandlers();
    return RunSim(*args, context.stop);
  };
}

}  // namespace

cli::CommandSpec SimCommand() {
  return {"sim",
          "Simulate a scenario (world, robot, HDL-32E, odometry, gyro, GNSS) into a log, or live",
          SetupSim};
}

}  // namespace navgraph::cli
