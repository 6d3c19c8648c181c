# The paper's min-max ground removal (Sec. 4.1) on the robot's own sensor: an HDL-32E
# capture decoded into revolutions. The same graph runs on a live sensor by swapping
# the source (graphs/hdl32e_live.yaml) or on a recorded log (--replay LOG).
#   build/navgraph run graphs/ground_removal_hdl32e.yaml [--out DIR] [--set pcap=FILE]
# Default input: a real HDL-32E capture (MRPT test data, BSD-3) from ../shared/data;
# its ground lies about 2 m below the sensor (fitted: z = -1.97 m, tilted 1.9 deg).
navgraph: 1
description: HDL-32E pcap -> revolutions -> min-max ground removal -> PCD.

vars:
  pcap: ${graph_dir}/../../shared/data/hdl32e/sample_velodyne_hdl32.pcap

nodes:
  lidar:
    type: velodyne.pcap_source
    params: {file: "${pcap}", port: 2368}

  decoder:
    type: velodyne.decoder
    params: {min_range: 1.0, frame_id: velodyne}

  ground_removal:
    type: perception.ground_removal
    concurrency: parallel
    params:
      cell_size: 0.5
      max_height_diff: 0.15
      ground_z_max: -1.5     # the road is ~2 m below the sensor: no cell above -1.5 m is ground

  obstacles:
    type: io.cloud_sink
    params: {path: "${out}/obstacles", mode: per_frame}

  ground:
    type: io.cloud_sink
    params: {path: "${out}/ground.pcd", mode: accumulate}

edges:
  - lidar.packets -> decoder.packets
  - decoder.cloud -> ground_removal.cloud
  - ground_removal.obstacles -> obstacles.cloud
  - ground_removal.ground -> ground.cloud
