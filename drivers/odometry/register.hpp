#pragma once

namespace navgraph::engine {
class Registry;
}

namespace navgraph::odometry {

// Registers odometry.wheel_source, imu.source (live: tcp://, tcp-listen://, udp:// or a
// file) and odometry.wheel_file_source, imu.file_source (replay of log files)
// (the list in register.cpp; a live kind and its replay twin *_file_source are one type).
void RegisterOdometryNodes(engine::Registry& registry);

}  // namespace navgraph::odometry
