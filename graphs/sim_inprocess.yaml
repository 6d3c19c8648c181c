# The simulator inside a graph (drivers.sim): the scenario's HDL-32E packets decoded and
# split by the min–max ground removal (paper Sec. 4.1), next to the simulator's ground
# truth of every point, all recorded. Deterministic (drivers.sim is a replay source).
#   build/navgraph run graphs/sim_inprocess.yaml --out out/inprocess
#   build/navgraph run graphs/sim_inprocess.yaml --set scenario=graphs/scenarios/monaco.yaml \
#       --set duration=60 --out out/monaco60
navgraph: 1
description: drivers.sim -> velodyne.decoder -> ground removal; sensors and ground truth recorded

vars:
  scenario: ${graph_dir}/scenarios/small.yaml
  duration: "-1"     # [s]; -1 = the scenario's
  every: "10"

nodes:
  sim:
    type: drivers.sim
    params: {scenario: "${scenario}", duration: "${duration}"}
  decoder:
    type: velodyne.decoder
    params: {min_range: 1.0, frame_id: velodyne}
  ground_removal:
    type: perception.ground_removal
    concurrency: parallel
    params: {cell_size: 0.5, max_height_diff: 0.15, ground_z_max: -1.2}
  obstacles:
    type: io.cloud_sink
    params: {path: "${out}/obstacles", every: "${every}"}

edges:
  - {from: sim.packets, to: decoder.packets, queue: 512}
  - decoder.cloud -> ground_removal.cloud
  - ground_removal.obstacles -> obstacles.cloud

record:
  file: "${out}/sim.mcap"
  ports: [sim.packets, sim.odom, sim.imu, sim.fix, sim.pose, sim.labels, sim.actors]
