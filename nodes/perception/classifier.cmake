# The SVM human classifier of paper Sec. 4.1 and its ROC / precision-recall curves, on
# OpenCV's cv::ml::SVM (the model file) and Eigen (batch scoring). OpenCV stays private: its
# headers are included only by the .cpp files (and the internal svm_model.hpp they share).
find_package(OpenCV REQUIRED COMPONENTS core ml imgproc imgcodecs)
navgraph_add_algorithm(NAME perception_classifier
  SOURCES perception/svm_classifier.cpp perception/curves.cpp
  PUBLIC_LINK Eigen3::Eigen
  PRIVATE_LINK ${OpenCV_LIBS}
  INCLUDE_DIRS ${NODES_INCLUDE}
  DOMAIN perception ADAPTERS perception/svm_node.cpp
  TESTS perception/curves_test.cpp perception/svm_classifier_test.cpp
  TEST_LIBS navgraph::perception_training opencv_core opencv_imgcodecs)
target_include_directories(navgraph_perception_classifier SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# Its offline training (navgraph train-svm): cross-validated grid search, Platt scaling, the
# final cv::ml::SVM. A library of its own so that the online nodes, which only load and score
# a model, do not depend on it; a program that trains links it.
navgraph_add_library(NAME perception_training
  SOURCES perception/svm_training.cpp
  PUBLIC_LINK navgraph::perception_classifier
  PRIVATE_LINK opencv_core opencv_ml
  INCLUDE_DIRS ${NODES_INCLUDE})
target_include_directories(navgraph_perception_training SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
