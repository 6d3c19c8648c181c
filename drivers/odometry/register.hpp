#pragma once

namespace navgraph::engine {
class Registry;
}

namespace navgraph::odometry {

// Registers odometry.wheel_source, imu.source (live: tcp://, tcp-listen://, udp:// or a
// file) and odometry.wheel_file_source, imu.file_source (replay of log files): each of the
// functions below (register.cpp).
void RegisterOdometryNodes(engine::Registry& registry);

// One per node type, each defined in the adapter file named after the kind; a live kind
// and its replay twin (*_file_source) are one type.
void RegisterWheelSourceNode(engine::Registry& registry);  // odometry.wheel_source, _file_source
void RegisterImuSourceNode(engine::Registry& registry);    // imu.source, imu.file_source

}  // namespace navgraph::odometry
