# Run 2 of the three-run merge example (paper Sec. 6.2: partial maps of several runs
# merged into one). The default city:
#   west along the north avenue, south down the middle street, east along the south street.
# The three runs share stretches of street and crossings, each starts somewhere else and
# at another time of day (other people about), and each is mapped in its own frame.
#   scripts/merge_example.sh   (docs/mapping-merge.md)
navgraph_scenario: 1
name: merge_run2
description: default city, merge example run 2
start_time: 2026-06-01T11:00:00Z
duration: 0          # until the robot stops at the end of the route

world:               # the default scenario's city (graphs/scenarios/default.yaml)
  procedural: {seed: 7, blocks_x: 5, blocks_y: 4}
  props: {seed: 3}
  mesh: {ground_cell: 0.2, ground_elevation: 0.12}

route:
  waypoints: [[221, 100], [-16, 100], [-16, -108], [156, -108]]

robot:
  limits: {max_speed: 1.5, max_acceleration: 0.5, max_curvature: 1.0, max_curvature_rate: 1.0}
  follower: {cruise_speed: 1.4, lookahead: 3.0}

crowd: {seed: 41, pedestrians: 30, near_route: 25, moving_cars: 3}

lidar: {seed: 42, range_noise: 0.02, mount: [0.3, 0.0, 1.5]}
wheels: {seed: 43, rate_hz: 50, scale_error_left: 0.005, scale_error_right: -0.003}
gyro: {seed: 44, rate_hz: 100, bias: 0.002}
gnss: {seed: 45, rate_hz: 5}
