# ICP head to head on the HDL-32E pair and KITTI 00: ours next to PCL ICP / GICP and
# Open3D point-to-plane (docs/mapping-icp.md). PCL's registration and features and Open3D
# are needed by this bench only.
find_package(PCL 1.12 REQUIRED COMPONENTS registration features)
find_package(Open3D REQUIRED)
find_package(OpenMP REQUIRED)
add_executable(mapping_icp_bench mapping_icp_bench.cpp)
target_link_libraries(mapping_icp_bench PRIVATE navgraph::mapping_icp navgraph::io
  pcl_registration pcl_features pcl_kdtree pcl_search pcl_common Open3D::Open3D
  OpenMP::OpenMP_CXX)
target_include_directories(mapping_icp_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(mapping_icp_bench PRIVATE NAVGRAPH_DATA_DIR="${NAVGRAPH_DATA_DIR}")
navgraph_set_target_properties(mapping_icp_bench)
# GCC 12 reports a false -Warray-bounds inside Eigen's umeyama (Umeyama.h:157, a 3-vector
# assigned to a 4×4 block) as PCL's ICP instantiates it; not our code.
target_compile_options(mapping_icp_bench PRIVATE -Wno-array-bounds)
