#!/usr/bin/env bash
# Localization on the digital map, in simulation (docs/localization.md):
#  1. navgraph sim drives the scenario (default: the main job's 1.5 km route) and writes
#     the log, the ground truth and digital_map.osm, the map a robot would download (with
#     --realistic through the realistic map-error model: buildings shifted, turned,
#     simplified, 10 % missing, 5 % gone from the world);
#  2. graphs/localization.yaml replays the log: perception, then localization.localizer
#     on the digital map, started at the true first pose (no GNSS);
#  3. navgraph eval scores the pose in the map frame with no alignment, and the dead
#     reckoning alone the same way.
# Usage: bash scripts/run_localization.sh [--realistic] [SCENARIO] [OUT]
# Environment: NAVGRAPH_BUILD_DIR (default build), NAVGRAPH_SKIP_BUILD=1 to use it as it is.
set -euo pipefail
cd "$(dirname "$0")/.."
realistic=0
if [ "${1:-}" = "--realistic" ]; then realistic=1; shift; fi
scenario=${1:-graphs/scenarios/default.yaml}
out=${2:-out/localization}
[ "${NAVGRAPH_SKIP_BUILD:-0}" = 1 ] || NAVGRAPH_BUILD_TARGETS=navgraph bash scripts/build.sh > /dev/null
bin=${NAVGRAPH_BUILD_DIR:-build}/navgraph
rm -rf "$out"
mkdir -p "$out"
if [ "$realistic" = 1 ]; then
  # The same scenario with world.digital_map: realistic.
  python3 - "$scenario" "$out/scenario.yaml" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
if not re.search(r"^world:\s*$", text, re.M):
    sys.exit(f"{sys.argv[1]}: no 'world:' section to add digital_map to")
text = re.sub(r"^world:\s*$", "world:\n  digital_map: realistic", text, count=1, flags=re.M)
open(sys.argv[2], "w").write(text)
PY
  scenario="$out/scenario.yaml"
fi
"$bin" sim "$scenario" --out "$out/sim" --no-pcap -q
read -r lat lon < <(python3 -c "import json,sys; g=json.load(open(sys.argv[1]))['georeference']; print(g['latitude'], g['longitude'])" "$out/sim/summary.json")
read -r x y heading < <(python3 - "$out/sim/ground_truth/trajectory.tum" <<'PY'
import math, sys
for line in open(sys.argv[1]):
    if line.startswith("#"): continue
    t, x, y, z, qx, qy, qz, qw = map(float, line.split())
    print(x, y, math.degrees(2 * math.atan2(qz, qw)))
    break
PY
)
"$bin" run graphs/localization.yaml --replay "$out/sim/sensors.mcap" --fast \
  --out "$out/run" --set map="$out/sim/digital_map.osm" --set origin_lat="$lat" \
  --set origin_lon="$lon" --set initial_x="$x" --set initial_y="$y" \
  --set initial_heading="$heading" -q
"$bin" eval "$out/run" --truth "$out/sim" --no-map --align none \
  --trajectory "$out/run/localization.tum" --report "$out/run/eval.json" -q
"$bin" eval "$out/run" --truth "$out/sim" --no-map --align none \
  --trajectory "$out/run/dead_reckoning.tum" --report "$out/run/eval_dead_reckoning.json" -q
python3 - "$out/run" "$out/sim/ground_truth/trajectory.tum" <<'PY'
import bisect, json, math, sys
run, truth = sys.argv[1], sys.argv[2]
for name, label in (("eval.json", "localization"), ("eval_dead_reckoning.json", "dead reckoning alone")):
    t = json.load(open(f"{run}/{name}"))["trajectory"]
    p, r = t["ate_translation_m"], t["ate_rotation_deg"]
    lost = t["lost"]
    print(f"{label}, map frame, no alignment: position RMSE {p['rmse']:.3f} m, p95 {p['p95']:.3f} m, "
          f"max {p['max']:.3f} m; heading RMSE {r['rmse']:.3f} deg, max {r['max']:.3f} deg; "
          f"above {lost['threshold_m']:g} m for {lost['seconds']:.1f} s (longest "
          f"{lost['longest_seconds']:.1f} s); {t['associated']} poses")
def rows(f):
    return [[float(v) for v in l.split()] for l in open(f) if not l.startswith("#")]
true = rows(truth)
stamps = [r[0] for r in true]
for name in ("localization.tum", "dead_reckoning.tum"):
    last = rows(f"{run}/{name}")[-1]
    T = true[min(bisect.bisect_left(stamps, last[0]), len(true) - 1)]
    print(f"{name}: {math.hypot(last[1] - T[1], last[2] - T[2]):.3f} m off at the end of the route")
PY
