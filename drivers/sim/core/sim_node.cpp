// drivers.sim: a scenario simulated in-process as a source node, its sensors emitted as
// the real drivers' source nodes emit them and its ground truth beside them. The work is
// in the simulator library (simulator.hpp, messages.hpp), which knows nothing of the
// engine.

#include <chrono>
#include <filesystem>
#include <memory>
#include <thread>

#include "navgraph/engine/registry.hpp"
#include "sim/core/messages.hpp"
#include "sim/core/register.hpp"
#include "sim/core/scenario.hpp"

namespace navgraph::sim {
namespace {

struct SimNodeConfig {
  std::string scenario;
  double duration = -1.0;  // [s]; < 0: the scenario's
  double rate = 0.0;       // 0: as fast as the graph takes it; k: k × real time
};

const engine::ConfigBinder<SimNodeConfig>& Binder() {
  static const engine::ConfigBinder<SimNodeConfig> binder = [] {
    engine::ConfigBinder<SimNodeConfig> b;
    b.Required("scenario", &SimNodeConfig::scenario, "Scenario YAML file (graphs/scenarios/)")
        .Param("duration", &SimNodeConfig::duration, "s",
               "Simulated time; < 0 = the scenario's (0 there: to the end of the route)",
               engine::Between(-1.0, 86400.0))
        .Param("rate", &SimNodeConfig::rate, "x",
               "Pace the outputs at this many times real time; 0 = as fast as the graph "
               "takes them",
               engine::Between(0.0, 1000.0));
    return b;
  }();
  return binder;
}

// Port indices: the order of the outputs RegisterSimNode declares.
constexpr int kOutPackets = 0, kOutOdom = 1, kOutImu = 2, kOutFix = 3, kOutPose = 4, kOutLabels = 5,
              kOutActors = 6;

class SimSource : public engine::SourceNode {
 public:
  explicit SimSource(SimNodeConfig c) : config_(std::move(c)) {}

  void Open() override {
    Scenario s = LoadScenario(config_.scenario);
    if (config_.duration >= 0) s.duration = config_.duration;
    sim_ = std::make_unique<Simulator>(std::move(s));
    MessageOutputs o;
    o.packet = Forward<msgs::RawPacket>(kOutPackets);
    o.odometry = Forward<msgs::WheelOdometry>(kOutOdom);
    o.imu = Forward<msgs::Imu>(kOutImu);
    o.fix = Forward<msgs::GnssFix>(kOutFix);
    o.pose = Forward<msgs::PoseStamped>(kOutPose);
    o.labels = Forward<msgs::PointLabels>(kOutLabels);
    o.actors = Forward<msgs::Detections>(kOutActors);
    sink_ = std::make_unique<MessageSink>(*sim_, std::move(o));
    start_ = std::chrono::steady_clock::now();
  }

  engine::PollResult Poll(engine::Emitter& out, const std::stop_token& stop) override {
    if (stop.stop_requested()) return engine::PollResult::kEnd;
    emitter_ = &out;
    // 10 ms of simulation per poll: ≈18 packets, so a stop is seen promptly.
    const bool more = sim_->RunUntil(sim_->time() + 0.01, *sink_);
    if (config_.rate > 0) {
      const auto due = start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                    std::chrono::duration<double>(sim_->time() / config_.rate));
      std::this_thread::sleep_until(due);
    }
    return more ? engine::PollResult::kMore : engine::PollResult::kEnd;
  }

  void Flush(engine::Emitter& out) override {
    if (!sink_) return;
    emitter_ = &out;
    sink_->Flush();
  }

 private:
  template <class T>
  std::function<void(std::shared_ptr<T>)> Forward(int port) {
    return [this, port](std::shared_ptr<T> m) { emitter_->Emit<T>(port, std::move(m)); };
  }

  SimNodeConfig config_;
  std::unique_ptr<Simulator> sim_;
  std::unique_ptr<MessageSink> sink_;
  engine::Emitter* emitter_ = nullptr;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

void RegisterSimNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "drivers.sim";
  t.summary = "The simulator in-process: a scenario's sensors and ground truth";
  t.description =
      "Simulates a scenario (docs/simulator.md: a procedural or OpenStreetMap city, "
      "pedestrians, a robot following its route) and emits what the robot's drivers would: "
      "HDL-32E packets (feed a velodyne.decoder), wheel odometry, gyro samples and GNSS "
      "fixes decoded from the simulated lines by the real decoders; and the ground truth: "
      "the robot's pose, every decoded point's class and instance (PointLabels, in the "
      "order of a velodyne.decoder configured as the scenario's ground_truth section), the "
      "pedestrians and cars. A replay source: deterministic, it never drops.";
  t.outputs = {
      engine::Port<msgs::RawPacket>("packets", "HDL-32E data packets, 1808/s"),
      engine::Port<msgs::WheelOdometry>("odom", "Wheel odometry ($ODOM, wheels.rate_hz)"),
      engine::Port<msgs::Imu>("imu", "Gyro yaw rate ($GYRO, gyro.rate_hz)"),
      engine::Port<msgs::GnssFix>("fix", "GNSS fixes (NMEA GGA+RMC, gnss.rate_hz)"),
      engine::Port<msgs::PoseStamped>("pose", "Ground truth: the robot's base in the map frame"),
      engine::Port<msgs::PointLabels>("labels", "Ground truth: each revolution's points labelled"),
      engine::Port<msgs::Detections>("actors", "Ground truth: pedestrians and cars (10 Hz)"),
  };
  t.params = Binder().specs();
  t.source_mode = engine::SourceMode::kReplay;
  t.check = [](const engine::ParamValues& v) -> std::string {
    const SimNodeConfig c = Binder().Build(v);
    if (!std::filesystem::is_regular_file(c.scenario))
      return "scenario '" + c.scenario + "' does not exist";
    try {
      LoadScenario(c.scenario);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  };
  t.make_source = [](const engine::ParamValues& v) {
    return std::make_unique<SimSource>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::sim
