# Tests of the perception algorithms, one file per part (nodes/perception/<part>.cmake).
include(clustering.cmake)
include(features.cmake)
include(classifier.cmake)
include(tracking.cmake)
include(obstacle_grid.cmake)
include(recognition.cmake)
include(nodes.cmake)
