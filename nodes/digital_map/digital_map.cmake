# The digital map (paper Sec. 3): OpenStreetMap files read with libosmium (expat for .osm,
# zlib for .osm.pbf and .osm.gz, bzip2 for .osm.bz2), projected with PROJ into a local
# metric frame. Its own layer (docs/architecture.md): below the algorithms and the
# drivers, which both read maps; libosmium and PROJ stay inside its .cpp files.
find_package(PROJ REQUIRED CONFIG)
find_package(EXPAT REQUIRED)
find_package(BZip2 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_path(OSMIUM_INCLUDE_DIR osmium/version.hpp REQUIRED)
# OpenCV draws the model image and its distance transform (model_image.cpp only).
find_package(OpenCV REQUIRED COMPONENTS core imgproc)

navgraph_add_algorithm(NAME digital_map
  SOURCES digital_map/local_frame.cpp digital_map/osm_file.cpp digital_map/digital_map.cpp
    digital_map/model_image.cpp digital_map/walls.cpp digital_map/osm_writer.cpp
    digital_map/map_errors.cpp
  PUBLIC_LINK Eigen3::Eigen
  PRIVATE_LINK PROJ::proj EXPAT::EXPAT BZip2::BZip2 ZLIB::ZLIB Threads::Threads opencv_core
    opencv_imgproc
  INCLUDE_DIRS ${NODES_INCLUDE}
  TESTS digital_map/local_frame_test.cpp digital_map/osm_file_test.cpp
    digital_map/digital_map_test.cpp digital_map/model_image_test.cpp
    digital_map/map_errors_test.cpp)
target_include_directories(navgraph_digital_map SYSTEM PRIVATE ${OSMIUM_INCLUDE_DIR}
  ${OpenCV_INCLUDE_DIRS})
