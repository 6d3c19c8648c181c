# Memory against time (docs/mapping.md): the robot drives the same block of the default
# city twice. A mapper whose memory grows with the mapped area, not with the time driven,
# peaks at about the same memory after the second lap as after the first:
#   build/navgraph sim graphs/scenarios/memory/two_laps.yaml --out out/laps2 --no-pcap
#   build/navgraph sim graphs/scenarios/memory/two_laps.yaml --out out/laps1 --no-pcap \
#       --duration 330
#   /usr/bin/time -v build/navgraph run graphs/mapping.yaml --replay out/lapsN/sensors.mcap \
#       --fast --out out/lapsN/mapping
navgraph_scenario: 1
name: two_laps
description: default city, one block driven twice
start_time: 2026-06-01T10:00:00Z
duration: 0          # until the robot stops at the end of the route

world:               # the default scenario's city (graphs/scenarios/default.yaml)
  procedural: {seed: 7, blocks_x: 5, blocks_y: 4}
  props: {seed: 3}
  mesh: {ground_cell: 0.2, ground_elevation: 0.12}

route:
  waypoints: [[-124, -8], [-16, -8], [-16, 100], [-124, 100], [-124, -8], [-16, -8],
              [-16, 100], [-124, 100], [-124, -8]]

robot:
  limits: {max_speed: 1.5, max_acceleration: 0.5, max_curvature: 1.0, max_curvature_rate: 1.0}
  follower: {cruise_speed: 1.4, lookahead: 3.0}

crowd: {seed: 61, pedestrians: 30, near_route: 25, moving_cars: 3}

lidar: {seed: 62, range_noise: 0.02, mount: [0.3, 0.0, 1.5]}
wheels: {seed: 63, rate_hz: 50, scale_error_left: 0.005, scale_error_right: -0.003}
gyro: {seed: 64, rate_hz: 100, bias: 0.002}
gnss: {seed: 65, rate_hz: 5}
