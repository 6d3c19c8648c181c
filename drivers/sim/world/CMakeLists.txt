# drivers/sim/world — the world description and its mesh (world.hpp), the procedural
# city, the mesh builder, props, routes and the top-down picture.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
navgraph_add_library(NAME sim_world
  SOURCES world.cpp procedural_city.cpp props.cpp route.cpp render.cpp
  PUBLIC_LINK Eigen3::Eigen navgraph::digital_map
  PRIVATE_LINK opencv_core opencv_imgproc opencv_imgcodecs
  INCLUDE_DIRS ${SIM_INCLUDE})
target_include_directories(navgraph_sim_world SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
