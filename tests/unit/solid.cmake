# Tests of the solid module: meshlod_add_test(test_name file.cpp ...)
meshlod_add_test(test_solid
  ${CMAKE_CURRENT_LIST_DIR}/solid/test_solid_octree.cpp
  ${CMAKE_CURRENT_LIST_DIR}/solid/test_reconstruct_solid.cpp)
