find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
navgraph_add_test(recognition_test recognition_test.cpp
  LIBS navgraph::perception_recognition navgraph::perception_frontend navgraph::perception_dataset navgraph::perception_render
       ${OpenCV_LIBS})
target_include_directories(recognition_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
