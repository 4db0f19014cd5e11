# Tests of the geometry module: meshlod_add_test(test_name file.cpp ...)
meshlod_add_test(test_geometry_2d
  ${CMAKE_CURRENT_LIST_DIR}/geometry/test_predicates.cpp
  ${CMAKE_CURRENT_LIST_DIR}/geometry/test_delaunay_2d.cpp)
