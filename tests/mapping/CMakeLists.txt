# Tests of the mapping algorithms. Most are declared beside their library
# (nodes/mapping/<part>.cmake, TESTS); these files hold the end-to-end ones.
include(pose_graph.cmake)
include(merge.cmake)
include(eval.cmake)
include(nodes.cmake)
