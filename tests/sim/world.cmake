# Tests of drivers/sim/world: the procedural city, props, routes and the top-down picture.
navgraph_add_test(sim_world_city_test world_city_test.cpp LIBS navgraph::sim_world)
navgraph_add_test(sim_world_props_test world_props_test.cpp LIBS navgraph::sim_world)
navgraph_add_test(sim_world_route_test world_route_test.cpp LIBS navgraph::sim_world)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
navgraph_add_test(sim_world_render_test world_render_test.cpp
  LIBS navgraph::sim_world opencv_core opencv_imgcodecs)
target_include_directories(sim_world_render_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
