# Fuzz targets of the engine itself; the drivers' and the MCAP reader's live with their
# tests (tests/velodyne, tests/log). scripts/fuzz.sh builds and runs them.
navgraph_add_fuzzer(graph_loader_fuzz graph_loader_fuzz.cpp LIBS navgraph_test_support)
