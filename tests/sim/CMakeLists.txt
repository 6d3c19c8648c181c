# Tests of the simulator, one file per part (drivers/sim/<part>).
include(world.cmake)
include(mesh.cmake)
include(osm.cmake)
include(crowd.cmake)
include(robot.cmake)
include(core.cmake)
