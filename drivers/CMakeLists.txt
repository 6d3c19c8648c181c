# Drivers of the outside world. Each folder is a plain library (no engine) and, where
# it has nodes, a thin adapter library `<name>_nodes`; see drivers/README.md.
set(DRIVERS_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(net)        # pcap files, UDP sockets
add_subdirectory(velodyne)   # HDL-32E packets -> revolutions
add_subdirectory(stream)     # line streams over TCP/UDP/files
add_subdirectory(nmea)       # GNSS NMEA 0183
add_subdirectory(odometry)   # wheel encoders, gyro/IMU
add_subdirectory(sim)         # the simulator: world, crowd, robot, sensors
