# Tests of the SVM human classifier, its training and its curves
# (nodes/perception/classifier.cmake).
# OpenCV only to read back the PNG plot.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
navgraph_add_test(perception_curves_test curves_test.cpp
  LIBS navgraph::perception_classifier opencv_core opencv_imgcodecs)
target_include_directories(perception_curves_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
navgraph_add_test(perception_svm_classifier_test svm_classifier_test.cpp
  LIBS navgraph::perception_classifier navgraph::perception_training)
