# A small, fast scenario for tests: a 3 × 3-block city, 20 s of driving along a street,
# 10 pedestrians, 1 moving car.
#   build/navgraph sim graphs/scenarios/small.yaml --out out/small
navgraph_scenario: 1
name: small
description: 3 x 3 blocks, 20 s, 10 pedestrians
start_time: 2026-06-01T09:00:00Z
duration: 20

world:
  procedural: {seed: 5, blocks_x: 3, blocks_y: 3, edge_depth: 0}
  props: {seed: 5}
  mesh: {ground_cell: 0.2, ground_elevation: 0.12}   # block interiors at sidewalk level

route:
  auto: {length: 600}

robot:
  follower: {cruise_speed: 1.4}

crowd: {seed: 5, pedestrians: 10, near_route: 20, moving_cars: 1}
lidar: {seed: 5}
wheels: {seed: 6}
gyro: {seed: 7}
gnss: {seed: 8, rate_hz: 5}
