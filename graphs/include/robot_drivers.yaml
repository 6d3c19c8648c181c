# (graphs/include/: fragments that graphs include; not graphs of their own.)
# The robot's drivers — the HDL-32E on UDP, wheel odometry and the gyro — wired into the
# perception pipeline of perception_pipeline.yaml (decoder, deskew, dead reckoning). On a
# log (--replay) the engine replaces these sources by the log's messages on the same
# ports; live they read the sensors (or the simulator served live over loopback).
navgraph: 1
description: HDL-32E, wheel odometry and gyro drivers -> decoder, deskew, dead reckoning

vars:
  lidar_url: udp://127.0.0.1:2368
  odom_url: udp://127.0.0.1:5601
  gyro_url: udp://127.0.0.1:5602

nodes:
  lidar:
    type: velodyne.udp_source
    params: {url: "${lidar_url}"}
  odom:
    type: odometry.wheel_source
    params:
      url: "${odom_url}"
      stamp: sensor          # the simulator stamps its lines with the sensor clock
      ticks_per_revolution: 4096
      wheel_radius_left: 0.15
      wheel_radius_right: 0.15
      track_width: 0.5
  gyro:
    type: imu.source
    params: {url: "${gyro_url}", stamp: sensor}

edges:
  - {from: lidar.packets, to: decoder.packets, queue: 512}
  - {from: odom.odom, to: deskew.odom, queue: 16}
  - {from: gyro.imu, to: deskew.imu, queue: 32}
  - odom.odom -> odometry.odom
  - gyro.imu -> odometry.imu
