# drivers/sim — the simulator (docs/simulator.md): a world (procedural city or
# OpenStreetMap), pedestrians and cars, a robot, and its sensors ray-cast and written in
# the real formats. Each folder is a plain library; sim_nodes is the engine adapter.
set(SIM_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/..)

add_subdirectory(world)
add_subdirectory(mesh)
add_subdirectory(osm)
add_subdirectory(crowd)
add_subdirectory(robot)
include(core.cmake)
