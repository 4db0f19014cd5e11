list(APPEND MESHLOD_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/triangle_bvh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/surface_sampling.cpp
  ${CMAKE_CURRENT_LIST_DIR}/compare.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mesh_info.cpp
  ${CMAKE_CURRENT_LIST_DIR}/attribute_error.cpp
  ${CMAKE_CURRENT_LIST_DIR}/self_intersections.cpp
  ${CMAKE_CURRENT_LIST_DIR}/hausdorff_certificate.cpp
)
