# Labelled revolutions from simulated logs, for the scores and the SVM training.
navgraph_add_library(NAME perception_dataset
  SOURCES perception/training/labelled_scans.cpp
  PUBLIC_LINK navgraph::msgs Eigen3::Eigen
  PRIVATE_LINK navgraph::log navgraph::mcap navgraph::velodyne navgraph::localization
  INCLUDE_DIRS ${NODES_INCLUDE})
