# The mapping (graphs/mapping.yaml's perception + mapping.mapper) on the simulator running
# inside the graph (drivers.sim): no log, no sockets; deterministic. The simulator's true
# pose is recorded next to the estimate.
#   build/navgraph run graphs/sim_mapping.yaml --out out/sim_mapping
#   build/navgraph run graphs/sim_mapping.yaml --set scenario=graphs/scenarios/default.yaml \
#       --out out/sim_mapping
# (For a score against the truth, simulate to a log and replay graphs/mapping.yaml on it:
# navgraph eval needs the simulator's ground-truth files.)
navgraph: 1
description: drivers.sim -> the perception pipeline -> mapping.mapper; map, trajectory, pose graph

include:
  - file: include/perception_pipeline.yaml
    vars: {every: "100"}

vars:
  scenario: ${graph_dir}/scenarios/small.yaml
  duration: "-1"     # [s]; -1 = the scenario's
  mount_x: "0.3"
  mount_z: "1.5"

nodes:
  sim:
    type: drivers.sim
    params: {scenario: "${scenario}", duration: "${duration}"}
  mapper:
    type: mapping.mapper
    join: {policy: nearest, tolerance: 0.05}
    params:
      path: "${out}"
      mount_x: "${mount_x}"
      mount_z: "${mount_z}"

edges:
  - {from: sim.packets, to: decoder.packets, queue: 512}
  - {from: sim.odom, to: deskew.odom, queue: 16}
  - {from: sim.imu, to: deskew.imu, queue: 32}
  - sim.odom -> odometry.odom
  - sim.imu -> odometry.imu
  - human_remover.static -> mapper.cloud
  - {from: odometry.pose, to: mapper.odom, queue: 256}

record:
  file: "${out}/mapping.mcap"
  ports: [mapper.pose, mapper.path, sim.pose]
