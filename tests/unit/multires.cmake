# Tests of the multires module: progressive meshes, the .pm format, LOD chains, multi-triangulations.
meshlod_add_test(test_multires
  ${CMAKE_CURRENT_LIST_DIR}/multires/test_progressive_mesh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/multires/test_pm_format.cpp
  ${CMAKE_CURRENT_LIST_DIR}/multires/test_lod_chain.cpp
  ${CMAKE_CURRENT_LIST_DIR}/multires/test_mt.cpp
  ${CMAKE_CURRENT_LIST_DIR}/multires/test_hausdorff_bound.cpp
)
target_include_directories(test_multires PRIVATE ${CMAKE_CURRENT_LIST_DIR})
# test_hausdorff_bound checks the multi-triangulation's private error bound (src/multires/detail).
target_include_directories(test_multires PRIVATE ${PROJECT_SOURCE_DIR}/src)
