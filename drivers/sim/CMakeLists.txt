# drivers/sim — the simulator (docs/simulator.md): a world (procedural city or
# OpenStreetMap), pedestrians and cars, a robot, and its sensors ray-cast and written in
# the real formats. Each folder is a plain library; sim_nodes is the engine adapter.
set(SIM_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/..)

foreach(part world mesh osm crowd robot)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/core.cmake)
  include(core.cmake)
endif()
