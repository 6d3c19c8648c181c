# Localization on the digital map (paper Sec. 3): the drivers and the perception of
# graphs/include/perception_pipeline.yaml (whose human remover gives the static cloud of
# every revolution) feeding localization.localizer, which corrects the dead reckoning
# with the heading of the dominant wall normals and with wall matching against the
# model image of an OpenStreetMap file. The same file runs live, on a log, and against
# the simulator served live; GNSS is not used.
#   build/navgraph sim graphs/scenarios/default.yaml --out out/loc/sim
#   bash scripts/run_localization.sh            # the whole run on the default route
# Variables: map (the OSM file), origin_lat / origin_lon (the map frame's origin),
# initial_x / initial_y / initial_heading (the start in that frame, metres and degrees).
# Outputs (under --out): localization.tum, updates.csv, localization.json.
navgraph: 1
description: HDL-32E + odometry + gyro -> people removed -> wall normals and wall matching on an OSM map -> map-frame pose

include:
  - include/robot_drivers.yaml
  - file: include/perception_pipeline.yaml
    vars: {every: "100"}   # perception's own outputs (static clouds, snapshots) every 10 s

vars:
  mount_x: "0.3"           # the sensor ahead of the wheel axle [m]
  mount_z: "1.5"
  map: ${out}/../sim/digital_map.osm
  origin_lat: "35.6812"    # the default procedural city's georeference
  origin_lon: "139.7671"
  initial_x: "0"
  initial_y: "0"
  initial_heading: "0"

nodes:
  localizer:
    type: localization.localizer
    join: {policy: nearest, tolerance: 0.05}
    params:
      map: "${map}"
      origin_lat: "${origin_lat}"
      origin_lon: "${origin_lon}"
      initial_x: "${initial_x}"
      initial_y: "${initial_y}"
      initial_heading: "${initial_heading}"
      mount_x: "${mount_x}"
      path: "${out}"

edges:
  - human_remover.static -> localizer.cloud
  - {from: odometry.pose, to: localizer.odom, queue: 256}

record:
  file: "${out}/localization.mcap"
  ports: [localizer.pose]
