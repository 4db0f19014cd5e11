meshlod_add_test(test_core
  ${CMAKE_CURRENT_LIST_DIR}/core/test_indexed_mesh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/core/test_connectivity.cpp
  ${CMAKE_CURRENT_LIST_DIR}/core/test_repair.cpp)
