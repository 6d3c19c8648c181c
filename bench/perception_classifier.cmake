# Batch scoring of the SVM human classifier next to OpenCV's SVM::predict on the same model.
# OpenCV core only for cv::setNumThreads (the single-thread OpenCV variant).
find_package(OpenCV REQUIRED COMPONENTS core)
add_executable(perception_classifier_bench perception_classifier_bench.cpp)
target_link_libraries(perception_classifier_bench PRIVATE navgraph::perception_classifier
  navgraph::perception_training opencv_core benchmark::benchmark)
target_include_directories(perception_classifier_bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
navgraph_set_target_properties(perception_classifier_bench)
