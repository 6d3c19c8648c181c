# The recognition front end on simulated scenes: declared with the library
# (nodes/perception/recognition.cmake).
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
target_include_directories(perception_recognition_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
