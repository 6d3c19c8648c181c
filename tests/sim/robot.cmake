# Tests of drivers/sim/robot: the kinematic model and route follower, the sensor sims read
# back by the real drivers (drivers/odometry, drivers/nmea), sky occlusion, $CMD lines.
navgraph_add_test(robot_kinematics_test robot_kinematics_test.cpp LIBS navgraph::sim_robot)
navgraph_add_test(robot_sensors_test robot_sensors_test.cpp
  LIBS navgraph::sim_robot navgraph::odometry navgraph::nmea navgraph::localization)
navgraph_add_test(robot_sky_test robot_sky_test.cpp LIBS navgraph::sim_robot)
navgraph_add_test(robot_command_test robot_command_test.cpp LIBS navgraph::sim_robot)
