# The main job's graph (scripts/run_default.sh): the robot's sensors — here replayed from
# the simulator's log — decoded into revolutions, motion-compensated with the wheel
# odometry and the gyro, and split into ground and obstacles by the paper's min–max
# ground removal (Sec. 4.1). The sources are the live drivers of robot_sensors.yaml, so
# the same file runs on the robot, against `navgraph sim --live`, or on a log:
#   build/navgraph sim graphs/scenarios/default.yaml --out out/default/sim
#   build/navgraph run graphs/sim_ground_removal.yaml --replay out/default/sim/sensors.mcap \
#       --fast --out out/default
#   build/navgraph sim graphs/scenarios/default.yaml --live &    # or live, over loopback
#   build/navgraph run graphs/sim_ground_removal.yaml --out out/live
navgraph: 1
description: HDL-32E + odometry + gyro -> revolutions, deskewed -> min-max ground removal

vars:
  lidar_url: udp://127.0.0.1:2368
  odom_url: udp://127.0.0.1:5601
  gyro_url: udp://127.0.0.1:5602
  every: "20"     # write every 20th revolution's clouds (2 s apart)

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

  decoder:
    type: velodyne.decoder
    params: {min_range: 1.0, frame_id: velodyne}
  deskew:
    type: localization.deskew
    join: {policy: nearest, tolerance: 0.05}
    params: {reference: start, track_width: 0.5, mount_x: 0.3}
  ground_removal:
    type: perception.ground_removal
    concurrency: parallel
    params: {cell_size: 0.5, max_height_diff: 0.15, ground_z_max: -1.2}
  obstacles:
    type: io.cloud_sink
    params: {path: "${out}/obstacles", every: "${every}"}
  ground:
    type: io.cloud_sink
    params: {path: "${out}/ground", every: "${every}"}

edges:
  - {from: lidar.packets, to: decoder.packets, queue: 512}
  - decoder.cloud -> deskew.cloud
  - odom.odom -> deskew.odom
  - gyro.imu -> deskew.imu
  - deskew.cloud -> ground_removal.cloud
  - ground_removal.obstacles -> obstacles.cloud
  - ground_removal.ground -> ground.cloud
