# Tests of the simulator, one file per part (drivers/sim/<part>).
foreach(part world mesh osm crowd robot core)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake)
    include(${part}.cmake)
  endif()
endforeach()
