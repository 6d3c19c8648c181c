# Tests of the perception algorithms. Most are declared beside their library
# (nodes/perception/<part>.cmake, TESTS); these files add what a test needs beyond it.
include(clustering.cmake)
include(classifier.cmake)
include(recognition.cmake)
include(nodes.cmake)
