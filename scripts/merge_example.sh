#!/usr/bin/env bash
# The three-run merge example (paper Sec. 2.3, 6.2; docs/mapping-merge.md): three runs
# through overlapping streets of the default city (graphs/scenarios/merge/run{1,2,3}.yaml),
# each started elsewhere and at another hour and each mapped in its own frame by
# graphs/mapping.yaml; `navgraph merge` then aligns them by their common territory (no
# initial guess), links and optimises them as one pose graph and writes one map, which
# `navgraph eval` scores against the three runs' ground truth.
#   out/merge/sim/runK        the simulated logs and truth
#   out/merge/runK            each run's map (as the main job's), with keyframes/
#   out/merge/merged          the merged map/, trajectories, pose_graph.g2o, map.png,
#                             merge.json, eval.json, eval.png
# Takes ≈15 min on 2 cores. Set NAVGRAPH_SKIP_SETUP=1 to skip setup and build.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${NAVGRAPH_SKIP_SETUP:-}" != 1 ]; then
  bash scripts/setup.sh
  NAVGRAPH_BUILD_TARGETS=navgraph bash scripts/build.sh
fi
out=out/merge
rm -rf "$out"
truths=()
for k in 1 2 3; do
  build/navgraph sim "graphs/scenarios/merge/run$k.yaml" --out "$out/sim/run$k" --no-pcap
  build/navgraph run graphs/mapping.yaml --replay "$out/sim/run$k/sensors.mcap" --fast \
    --out "$out/run$k"
  build/navgraph eval "$out/run$k" --truth "$out/sim/run$k" --align se3 --quiet
  truths+=("$out/sim/run$k")
done
build/navgraph merge "$out/run1" "$out/run2" "$out/run3" --out "$out/merged"
# One rigid alignment for all three runs: a run merged in the wrong place cannot hide.
build/navgraph eval "$out/merged" --truth "${truths[@]}" --align se3 \
  --png "$out/merged/eval.png"
echo
echo "merged map: $out/merged/map/ ($out/merged/map.png, $out/merged/eval.png)"
