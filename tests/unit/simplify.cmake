# Tests of the simplify module: meshlod_add_test(test_name file.cpp ...)
meshlod_add_test(test_simplify
  ${CMAKE_CURRENT_LIST_DIR}/simplify/test_simplify.cpp
  ${CMAKE_CURRENT_LIST_DIR}/simplify/test_quadric.cpp
  ${CMAKE_CURRENT_LIST_DIR}/simplify/test_volume_placement.cpp
  ${CMAKE_CURRENT_LIST_DIR}/simplify/test_vertex_clustering.cpp
  ${CMAKE_CURRENT_LIST_DIR}/simplify/test_decimation.cpp
  ${CMAKE_CURRENT_LIST_DIR}/simplify/test_pair_contraction.cpp
)
target_include_directories(test_simplify PRIVATE ${CMAKE_CURRENT_LIST_DIR})
meshlod_add_test(test_simplify_seams ${CMAKE_CURRENT_LIST_DIR}/simplify/test_simplify_seams.cpp)
target_include_directories(test_simplify_seams PRIVATE ${CMAKE_CURRENT_LIST_DIR})
meshlod_add_test(test_out_of_core ${CMAKE_CURRENT_LIST_DIR}/simplify/test_out_of_core.cpp)
meshlod_add_test(test_simplify_attributes ${CMAKE_CURRENT_LIST_DIR}/simplify/test_simplify_attributes.cpp)
target_include_directories(test_simplify_attributes PRIVATE ${CMAKE_CURRENT_LIST_DIR})
