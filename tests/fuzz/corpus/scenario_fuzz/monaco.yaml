# The real-city scenario: La Condamine, Monaco (≈700 × 690 m of OpenStreetMap; 446
# buildings, 457 road pieces, 103 crossings), projected to a local transverse Mercator
# frame centred on the box. A 1.85 km route along its streets through the waypoints
# (local metres) that ends by driving its first street again, 40 pedestrians near it.
# Map data © OpenStreetMap contributors (ODbL 1.0), from ../shared/data/osm.
#   build/navgraph sim graphs/scenarios/monaco.yaml --out out/monaco
navgraph_scenario: 1
name: monaco
description: La Condamine, Monaco, from OpenStreetMap; 1.85 km route with a loop
start_time: 2026-06-01T09:00:00Z
duration: 0

world:
  osm:
    file: "${scenario_dir}/../../../shared/data/osm/monaco-latest.osm.pbf"
    bbox: [43.7314, 7.41415, 43.7376, 7.42285]   # min_lat, min_lon, max_lat, max_lon
    seed: 2                                       # heights of untagged buildings
  props: {seed: 4}
  mesh: {ground_cell: 0.2}

route:
  waypoints: [[-110, -176], [-105, -26], [131, 313], [214, 252], [31, -217], [-110, -176],
              [-105, -26]]

robot:
  follower: {cruise_speed: 1.4}

crowd: {seed: 12, pedestrians: 40, near_route: 25, moving_cars: 4}
lidar: {seed: 1}
wheels: {seed: 31}
gyro: {seed: 32}
gnss: {seed: 33, rate_hz: 5}
