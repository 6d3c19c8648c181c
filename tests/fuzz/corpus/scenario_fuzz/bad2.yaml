navgraph_scenario: 1
world: {osm: {bbox: [1, 2, 3]}}
start_time: 2026-02-30T25:00:00Z
