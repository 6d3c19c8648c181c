# A live HDL-32E: packets from UDP port 2368 (the sensor's default destination),
# decoded into revolutions, ground removed. Stops with Ctrl-C (every sink is flushed).
#   build/navgraph run graphs/hdl32e_live.yaml [--set url=udp://192.168.1.70:2368]
# The same graph on a log (the `lidar` node becomes a player of the recorded packets,
# e.g. of graphs/hdl32e_record.yaml's log):
#   build/navgraph run graphs/hdl32e_live.yaml --replay out/hdl32e/hdl32e.mcap --fast
# To record the sensor alone: build/navgraph record graphs/hdl32e_live.yaml -o run.mcap
navgraph: 1
description: Live HDL-32E over UDP -> revolutions -> min-max ground removal -> PCD.

vars:
  url: udp://0.0.0.0:2368

nodes:
  lidar:
    type: velodyne.udp_source
    params: {url: "${url}"}

  decoder:
    type: velodyne.decoder
    params: {min_range: 1.0, frame_id: velodyne}

  ground_removal:
    type: perception.ground_removal
    params: {cell_size: 0.5, max_height_diff: 0.15, ground_z_max: -1.5}

  obstacles:
    type: io.cloud_sink
    params: {path: "${out}/obstacles", mode: per_frame}

edges:
  # 1808 packets/s: the default queue of 4 is 2 ms of packets, and a live source drops
  # the oldest when it is full; 512 rides out 0.28 s of a busy decoder.
  - {from: lidar.packets, to: decoder.packets, queue: 512}
  - decoder.cloud -> ground_removal.cloud
  - ground_removal.obstacles -> obstacles.cloud
