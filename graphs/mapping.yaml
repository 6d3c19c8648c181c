# Automatic 3D map construction on the robot (paper Sec. 2.3, 5): the perception of
# graphs/include/perception_pipeline.yaml — whose human remover takes the people out of
# every revolution — feeding mapping.mapper: keyframes every 2 m, ICP edges with the
# odometry as the initial guess, loop closure by ICP where the robot revisits a street,
# the pose graph optimised by Gauss–Newton on CHOLMOD, and the static clouds accumulated
# at the optimised poses in a voxel map that newer scans update.
# The same file runs live, on a log, and against the simulator served live:
#   build/navgraph run graphs/mapping.yaml --replay out/default/sim/sensors.mcap \
#       --fast --out out/default/mapping
#   build/navgraph sim graphs/scenarios/default.yaml --live &
#   build/navgraph run graphs/mapping.yaml --out out/live
# Outputs (under --out): map/ (map.pcd, map.ply, tiles/), trajectory.tum (the robot's
# base at the keyframes, map frame = the odometry frame at the first keyframe),
# lidar_trajectory.tum, pose_graph.g2o, map.png, mapping.json, mapping.mcap (poses).
# Score against the simulator's truth: build/navgraph eval OUT --truth SIM_DIR
navgraph: 1
description: HDL-32E + odometry + gyro -> people removed -> ICP + loop closure + pose graph -> 3D map

include:
  - include/robot_drivers.yaml
  - file: include/perception_pipeline.yaml
    vars: {every: "100"}   # perception's own outputs (static clouds, snapshots) every 10 s

vars:
  mount_x: "0.3"           # the sensor ahead of the wheel axle [m]
  mount_z: "1.5"

nodes:
  mapper:
    type: mapping.mapper
    join: {policy: nearest, tolerance: 0.05}
    params:
      path: "${out}"
      mount_x: "${mount_x}"
      mount_z: "${mount_z}"

edges:
  - human_remover.static -> mapper.cloud
  - {from: odometry.pose, to: mapper.odom, queue: 256}   # 50 Hz, held until the cloud catches up

record:
  file: "${out}/mapping.mcap"
  ports: [mapper.pose, mapper.path]
