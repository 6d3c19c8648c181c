#!/usr/bin/env bash
# The main job on the embedded default (README): installs what is needed, builds, then
#  1. simulates the default scenario (graphs/scenarios/default.yaml: a procedural city, a
#     1.5 km route with a loop, 40 pedestrians; needs no file outside the repository) into
#     out/default/sim: the sensors as a robot's MCAP log (HDL-32E packets, wheel odometry,
#     gyro, GNSS) with the ground truth (poses, per-point labels, pedestrians' tracks, the
#     world), and world.png — the city, the route, the robot's path and the tracks;
#  2. runs graphs/mapping.yaml on that log with profiling: the perception of Sec. 4.1-4.2
#     (decoding, deskewing, the min-max ground removal, clustering and split, the 342
#     features and the SVM, people tracking, the human remover) feeding the mapper of
#     Sec. 5 (keyframes, ICP edges, loop closure, the pose graph by Gauss-Newton on
#     CHOLMOD, the human-free map). out/default/mapping: map/ (map.pcd, map.ply, tiles/),
#     trajectory.tum, pose_graph.g2o, map.png, mapping.json, snapshots/*.png (every 10 s:
#     the people found and removed in red over the obstacle grid), profile/;
#  3. scores it against the ground truth (navgraph eval): eval.json and eval.png, the map
#     with the true (green) and estimated (blue) trajectories and any pedestrian points
#     left in the map in red.
# Pass --pcap to also write out/default/sim/lidar.pcap (≈2.4 GB for the whole route).
set -euo pipefail
cd "$(dirname "$0")/.."
pcap=--no-pcap
[ "${1:-}" = "--pcap" ] && pcap=
bash scripts/setup.sh
NAVGRAPH_BUILD_TARGETS=navgraph bash scripts/build.sh  # the CLI only; tests build with test.sh
out=out/default
rm -rf "$out"
build/navgraph sim graphs/scenarios/default.yaml --out "$out/sim" $pcap
build/navgraph run graphs/mapping.yaml --replay "$out/sim/sensors.mcap" --fast \
  --out "$out/mapping" --profile
build/navgraph eval "$out/mapping" --truth "$out/sim" --align se3 --png "$out/mapping/eval.png"
echo
echo "outputs in $out:"
ls "$out" "$out/sim" "$out/sim/ground_truth" "$out/mapping" "$out/mapping/map"
echo "$(ls "$out/mapping/snapshots" | wc -l) pictures in $out/mapping/snapshots;" \
  "the city: $out/sim/world.png; the map: $out/mapping/map.png and eval.png"
