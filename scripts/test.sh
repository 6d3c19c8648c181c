#!/usr/bin/env bash
# Installs what is needed, builds, and runs every test (unit, graph, CLI,
# find_package) with ctest. Before that, the tests of the engine and of every parser of
# outside bytes (MCAP, pcap, HDL-32E packets, NMEA, odometry lines, OpenStreetMap files,
# simulator scenarios, classifier models, map_server grids, keyframe indexes) and the
# simulated HDL-32E run once more under AddressSanitizer + UndefinedBehaviorSanitizer
# (build-asan/); set
# NAVGRAPH_SKIP_SANITIZERS=1 to leave that pass out.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh

if [ "${NAVGRAPH_SKIP_SANITIZERS:-0}" != 1 ]; then
  echo "== engine and parser tests under ASan + UBSan (build-asan/)"
  mkdir -p build-asan
  asan_tests="loader_test runtime_test record_replay_test codec_test mcap_test
    velodyne_hdl32e_test velodyne_pcap_test nmea_test odometry_test
    osm_world_test sim_scenario_test sim_lidar_test perception_svm_classifier_test perception_grid_io_test
    mapping_tum_test mapping_pose_graph_io_test mapping_map_builder_test mapping_keyframe_io_test"
  NAVGRAPH_BUILD_DIR=build-asan NAVGRAPH_BUILD_TARGETS="$(echo $asan_tests)" \
    bash scripts/build.sh -DNAVGRAPH_SANITIZE=address,undefined -DNAVGRAPH_BUILD_BENCH=OFF \
    > build-asan/build.log 2>&1 || { tail -50 build-asan/build.log; exit 1; }
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$PWD/tests/sanitizers/ubsan.supp"
  for t in $asan_tests; do
    exe=$(find build-asan/tests -type f -name "$t" | head -1)
    repeat=1
    [ "$t" = runtime_test ] && repeat=3
    echo "-- $t"
    "$exe" --gtest_brief=1 --gtest_repeat=$repeat
  done
fi

cd "${NAVGRAPH_BUILD_DIR:-build}"
ctest --output-on-failure -j "$(nproc)"
