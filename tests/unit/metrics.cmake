# Tests of the metrics module: meshlod_add_test(test_name file.cpp ...)
meshlod_add_test(test_metrics
  ${CMAKE_CURRENT_LIST_DIR}/metrics/test_point_triangle_distance.cpp
  ${CMAKE_CURRENT_LIST_DIR}/metrics/test_triangle_bvh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/metrics/test_surface_sampling.cpp
  ${CMAKE_CURRENT_LIST_DIR}/metrics/test_compare.cpp
  ${CMAKE_CURRENT_LIST_DIR}/metrics/test_mesh_info.cpp
  ${CMAKE_CURRENT_LIST_DIR}/metrics/test_attribute_error.cpp
  ${CMAKE_CURRENT_LIST_DIR}/metrics/test_self_intersections.cpp
  ${CMAKE_CURRENT_LIST_DIR}/metrics/test_hausdorff_certificate.cpp
)
