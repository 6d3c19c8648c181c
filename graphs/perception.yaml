# The perception on the robot (paper Sec. 4.1–4.2): the HDL-32E, wheel odometry and gyro
# drivers of robot_sensors.yaml feeding graphs/include/perception_pipeline.yaml — ground
# removal, clustering and split, the 342 features and the SVM, people tracking, the
# human remover (the static cloud every map is built from) and the obstacle grid.
# The same file runs live, on a log (the drivers are replaced by the log's messages),
# and against the simulator served live:
#   build/navgraph run graphs/perception.yaml --replay out/default/sim/sensors.mcap \
#       --fast --out out/default/perception
#   build/navgraph sim graphs/scenarios/default.yaml --live &
#   build/navgraph run graphs/perception.yaml --out out/live
# Outputs (under --out): static/ (PCD, every 10th revolution), snapshots/ (PNG),
# perception.mcap (people, detections, grids — opens in Foxglove).
navgraph: 1
description: HDL-32E + odometry + gyro -> ground, people (SVM + tracking), static cloud, grid

include:
  - include/robot_drivers.yaml
  - include/perception_pipeline.yaml

record:
  file: "${out}/perception.mcap"
  ports: [tracker.people, svm.detections, obstacle_grid.grid]
