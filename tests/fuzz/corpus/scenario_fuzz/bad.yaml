navgraph_scenario: 1
lidar: {mount: [1, 2]}
crowd: {pedestrians: -4}
route: {waypoints: [[0]]}
