# Decode an HDL-32E capture and record it: the raw packets (lossless, so a replay runs
# the same decoder) and the decoded revolutions (foxglove.PointCloud: the log opens in
# Foxglove) go to one MCAP log; each revolution is also written as a PCD file.
#   build/navgraph run graphs/hdl32e_record.yaml [--out DIR] [--set pcap=FILE]
#   build/navgraph info out/hdl32e/hdl32e.mcap
# Default input: a real HDL-32E capture (MRPT test data, BSD-3) from ../shared/data.
navgraph: 1
description: HDL-32E pcap -> revolutions, packets and clouds recorded to MCAP.

vars:
  pcap: ${graph_dir}/../../shared/data/hdl32e/sample_velodyne_hdl32.pcap
  rate: 0            # 0 = as fast as possible; 1 = the capture's own pace

nodes:
  lidar:
    type: velodyne.pcap_source
    params:
      file: ${pcap}
      port: 2368
      rate: ${rate}

  decoder:
    type: velodyne.decoder
    params:
      min_range: 1.0    # the lower lasers see the vehicle itself within 1 m
      frame_id: velodyne

  revolutions:
    type: io.cloud_sink
    params:
      path: ${out}/revolutions
      mode: per_frame

edges:
  - lidar.packets -> decoder.packets
  - decoder.cloud -> revolutions.cloud

record:
  file: "${out}/hdl32e.mcap"
  ports: [lidar.packets, decoder.cloud]
  compression: zstd
