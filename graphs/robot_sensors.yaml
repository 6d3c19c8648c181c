# The paper's robot sensors, live (Sec. 2.1: everything on Ethernet): the HDL-32E on
# UDP 2368, the wheel-encoder board and the gyro as line streams (our $ODOM/$GYRO
# protocol, docs/formats.md), a GNSS receiver serving NMEA 0183 on TCP. Each revolution
# is motion-compensated with the odometry and gyro samples nearest its stamp, and
# everything the sensors sent is recorded.
#   build/navgraph run graphs/robot_sensors.yaml --out run1          # live, recorded
#   build/navgraph record graphs/robot_sensors.yaml -o run1.mcap     # the sensors alone
#   build/navgraph run graphs/robot_sensors.yaml --replay run1/sensors.mcap --fast
# Deskew joins by stamp, so the clocks must agree: the HDL-32E stamps in its own
# µs-past-the-hour clock (synchronise it with the GNSS PPS input, as on the robot), and
# the boards here are stamped with the host's receive time. Without a match within the
# join tolerance a revolution passes uncorrected.
navgraph: 1
description: HDL-32E + wheel odometry + gyro + GNSS, live; revolutions deskewed; all recorded.

vars:
  lidar_url: udp://0.0.0.0:2368
  odom_url: udp://0.0.0.0:5601
  gyro_url: udp://0.0.0.0:5602
  gnss_url: tcp://192.168.1.20:5017

nodes:
  lidar:
    type: velodyne.udp_source
    params: {url: "${lidar_url}"}
  odom:
    type: odometry.wheel_source
    params:
      url: "${odom_url}"
      stamp: receive
      ticks_per_revolution: 4096
      wheel_radius_left: 0.15
      wheel_radius_right: 0.15
      track_width: 0.5
  gyro:
    type: imu.source
    params: {url: "${gyro_url}", stamp: receive}
  gnss:
    type: gnss.nmea_source
    params: {url: "${gnss_url}"}

  decoder:
    type: velodyne.decoder
    params: {min_range: 1.0, frame_id: velodyne}
  deskew:
    type: localization.deskew
    join: {policy: nearest, tolerance: 0.05}
    params: {reference: start, track_width: 0.5, mount_x: 0.3}
  clouds:
    type: io.cloud_sink
    params: {path: "${out}/clouds", mode: per_frame}

edges:
  # 1808 packets/s: the default queue of 4 is 2 ms of packets, and a live source drops
  # the oldest when it is full; 512 rides out 0.28 s of a busy decoder.
  - {from: lidar.packets, to: decoder.packets, queue: 512}
  - decoder.cloud -> deskew.cloud
  - odom.odom -> deskew.odom
  - gyro.imu -> deskew.imu
  - deskew.cloud -> clouds.cloud

record:
  file: "${out}/sensors.mcap"   # default ports: every source's outputs (the sensors)
