# drivers/sim/crowd — pedestrians (articulated bodies walking, crossing, standing, in
# groups, next to walls, trees and poles) and moving cars, as body parts for the ray caster.
navgraph_add_library(NAME sim_crowd
  SOURCES crowd.cpp body.cpp network.cpp geometry.cpp
  PUBLIC_LINK navgraph::sim_world
  PRIVATE_LINK navgraph::msgs
  INCLUDE_DIRS ${SIM_INCLUDE})
