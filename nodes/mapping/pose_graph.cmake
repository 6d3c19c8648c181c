# The pose graph and its optimiser of paper Sec. 5.1 (Eq. 3-9): SE(2)/SE(3), Gauss-Newton
# and Levenberg-Marquardt on the sparse information matrix, CHOLMOD with the symbolic
# analysis reused; g2o file I/O (docs/mapping-pose-graph.md).
# Debian's libsuitesparse-dev 5.12 ships no CMake config: find the libraries by hand.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
foreach(lib cholmod suitesparseconfig amd colamd camd ccolamd)
  find_library(NAVGRAPH_${lib}_LIBRARY ${lib} REQUIRED)
  list(APPEND NAVGRAPH_CHOLMOD_LIBRARIES ${NAVGRAPH_${lib}_LIBRARY})
endforeach()
navgraph_add_algorithm(NAME mapping_pose_graph
  SOURCES mapping/pose_graph.cpp mapping/pose_graph_solver.cpp mapping/pose_graph_io.cpp
  PUBLIC_LINK Eigen3::Eigen
  PRIVATE_LINK ${NAVGRAPH_CHOLMOD_LIBRARIES}
  INCLUDE_DIRS ${NODES_INCLUDE}
  TESTS mapping/pose_graph_test.cpp mapping/pose_graph_io_test.cpp)
target_include_directories(navgraph_mapping_pose_graph SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})
