# drivers/odometry — the wheel-encoder and gyro/IMU line protocol -> msgs::WheelOdometry
# and msgs::Imu (library); the odometry.* and
# imu.* source nodes (adapter). See drivers/README.md.
navgraph_add_domain(odometry REGISTER register.cpp LINK navgraph::odometry navgraph::stream)
navgraph_add_algorithm(NAME odometry
  SOURCES protocol.cpp decoders.cpp
  PUBLIC_LINK navgraph::msgs navgraph::stream
  INCLUDE_DIRS ${DRIVERS_INCLUDE}
  DOMAIN odometry ADAPTERS wheel_source_node.cpp imu_source_node.cpp)
