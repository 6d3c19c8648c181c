# Tests of the SVM human classifier, its training and its curves: declared with the library
# (nodes/perception/classifier.cmake). OpenCV only to read back the PNG plot.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
target_include_directories(perception_curves_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
