# Tests of the mapping algorithms, one file per part (nodes/mapping/<part>.cmake).
foreach(part pose_graph icp slam map merge eval nodes)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake)
    include(${part}.cmake)
  endif()
endforeach()
