# Tests of the mapping algorithms, one file per part (nodes/mapping/<part>.cmake).
include(pose_graph.cmake)
include(icp.cmake)
include(slam.cmake)
include(map.cmake)
include(merge.cmake)
include(eval.cmake)
include(nodes.cmake)
