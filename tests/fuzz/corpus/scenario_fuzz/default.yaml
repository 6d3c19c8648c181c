# The embedded default (docs/simulator.md): a procedural city of 5 × 4 blocks — varied
# buildings, two avenues, residential streets with sidewalks and 0.10–0.15 m kerbs,
# crossings, a park with lawns and gravel paths, two paved squares, street trees, lamps,
# bollards, benches and parked cars — and a robot driving a ~1.5 km route around a
# circuit of blocks that ends by driving its first street again (a loop to close), with
# 40 pedestrians gathered near the route and 4 moving cars. Needs no file outside the
# repository.
#   build/navgraph sim graphs/scenarios/default.yaml --out out/default/sim
navgraph_scenario: 1
name: default
description: procedural city, 1.5 km route with a loop, 40 pedestrians
start_time: 2026-06-01T09:00:00Z
duration: 0          # until the robot stops at the end of the route

world:
  procedural: {seed: 7, blocks_x: 5, blocks_y: 4}
  props: {seed: 3}
  mesh: {ground_cell: 0.2, ground_elevation: 0.12}   # block interiors at sidewalk level

route:
  auto: {length: 1500}

robot:
  limits: {max_speed: 1.5, max_acceleration: 0.5, max_curvature: 1.0, max_curvature_rate: 1.0}
  follower: {cruise_speed: 1.4, lookahead: 3.0}

crowd: {seed: 11, pedestrians: 40, near_route: 25, moving_cars: 4}

lidar: {seed: 1, range_noise: 0.02, mount: [0.3, 0.0, 1.5]}
wheels: {seed: 21, rate_hz: 50, scale_error_left: 0.005, scale_error_right: -0.003}
gyro: {seed: 22, rate_hz: 100, bias: 0.002}
gnss: {seed: 23, rate_hz: 5}
