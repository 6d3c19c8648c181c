# Tests of the world mesh (drivers/sim/mesh).
navgraph_add_test(mesh_builder_test mesh_builder_test.cpp LIBS navgraph::sim_mesh navgraph::msgs)
