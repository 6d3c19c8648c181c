# drivers/sim/robot — the robot's kinematic model and route follower (robot.hpp), its
# wheel encoders, gyro and GNSS written in their wire formats, sky occlusion
# (sensors.hpp), and the planner's $CMD line protocol (command.hpp).
navgraph_add_library(NAME sim_robot
  SOURCES robot.cpp sensors.cpp command.cpp
  PUBLIC_LINK navgraph::sim_world
  PRIVATE_LINK navgraph::stream
  INCLUDE_DIRS ${SIM_INCLUDE})
