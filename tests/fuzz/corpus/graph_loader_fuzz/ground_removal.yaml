# The paper's min-max ground removal (Sec. 4.1) on recorded scans.
#   build/navgraph run graphs/ground_removal.yaml [--out DIR] [--set scans=DIR] [--profile]
# Default input: KITTI odometry sequence 00, frames 0-5 (HDL-64E, sensor 1.73 m above
# the road; Geiger et al., CVPR 2012), from ../shared/data.
navgraph: 1
description: Min-max ground removal; obstacle points per frame and all ground points.

vars:
  scans: ${graph_dir}/../../shared/data/scans/kitti00
  rate_hz: 10

nodes:
  scans:
    type: io.cloud_source
    params:
      path: ${scans}
      rate_hz: ${rate_hz}
      frame_id: velodyne

  ground_removal:
    type: perception.ground_removal
    concurrency: parallel
    params:
      cell_size: 0.5
      max_height_diff: 0.15
      ground_z_max: -1.2      # the road is ~1.73 m below the sensor: no cell above -1.2 m is ground

  obstacles:
    type: io.cloud_sink
    params:
      path: ${out}/obstacles
      mode: per_frame

  ground:
    type: io.cloud_sink
    params:
      path: ${out}/ground.pcd
      mode: accumulate

edges:
  - scans.cloud -> ground_removal.cloud
  - ground_removal.obstacles -> obstacles.cloud
  - ground_removal.ground -> ground.cloud
