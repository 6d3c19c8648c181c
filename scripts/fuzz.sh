#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan+UBSan, coverage) in build-fuzz/ and runs
# one of them: scripts/fuzz.sh TARGET [SECONDS] [extra libFuzzer flags...]
# Targets: graph_loader_fuzz, hdl32e_packet_fuzz, pcap_reader_fuzz, mcap_reader_fuzz,
# nmea_decoder_fuzz, odometry_protocol_fuzz (docs/testing.md).
# New inputs go to build-fuzz/corpus/TARGET; crashes to build-fuzz/crashes/. The seed
# corpus tests/fuzz/corpus/TARGET is also replayed once by ctest in the normal build.
set -euo pipefail
cd "$(dirname "$0")/.."
target=${1:?usage: scripts/fuzz.sh TARGET [SECONDS] [libFuzzer flags...]}
seconds=${2:-60}
shift $(( $# >= 2 ? 2 : 1 ))
build=${NAVGRAPH_FUZZ_BUILD_DIR:-build-fuzz}
CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DNAVGRAPH_FUZZ=ON -DNAVGRAPH_BUILD_BENCH=OFF > /dev/null
cmake --build "$build" --target "$target"
exe=$(find "$build" -type f -name "$target" -perm -u+x | head -1)
mkdir -p "$build/corpus/$target" "$build/crashes"
# A hang is a finding too: 30 s per input (libFuzzer waits 20 min by default).
exec "$exe" -max_total_time="$seconds" -timeout=30 -artifact_prefix="$build/crashes/" "$@" \
  "$build/corpus/$target" "tests/fuzz/corpus/$target"
