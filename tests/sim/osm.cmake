# drivers/sim/osm: the OpenStreetMap world (the reader and the frame are tested with the
# digital map, tests/digital_map/).
navgraph_add_test(osm_world_test osm_world_test.cpp LIBS navgraph::sim_osm)
find_package(EXPAT REQUIRED)
find_package(BZip2 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
# The test counts the Monaco buildings itself with a plain osmium handler.
target_include_directories(osm_world_test SYSTEM PRIVATE ${OSMIUM_INCLUDE_DIR})
target_link_libraries(osm_world_test PRIVATE EXPAT::EXPAT BZip2::BZip2 ZLIB::ZLIB Threads::Threads)
target_compile_definitions(osm_world_test PRIVATE
  NAVGRAPH_SIM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
