# drivers/sim/osm — the world from OpenStreetMap (osm_world.hpp) in a local transverse
# Mercator frame (geo.hpp). libosmium reads .osm (expat) and .osm.pbf (zlib; bzip2 for
# .osm.bz2); PROJ projects. Both stay inside the .cpp files.
find_package(PROJ REQUIRED CONFIG)
find_package(EXPAT REQUIRED)
find_package(BZip2 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_path(OSMIUM_INCLUDE_DIR osmium/version.hpp REQUIRED)

navgraph_add_library(NAME sim_osm
  SOURCES geo.cpp osm_world.cpp
  PUBLIC_LINK navgraph::sim_world
  PRIVATE_LINK PROJ::proj EXPAT::EXPAT BZip2::BZip2 ZLIB::ZLIB Threads::Threads
  INCLUDE_DIRS ${SIM_INCLUDE})
target_include_directories(navgraph_sim_osm SYSTEM PRIVATE ${OSMIUM_INCLUDE_DIR})
