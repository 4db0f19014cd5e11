list(APPEND MESHLOD_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/progressive_mesh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pm_format.cpp
  ${CMAKE_CURRENT_LIST_DIR}/lod_chain.cpp
  ${CMAKE_CURRENT_LIST_DIR}/multi_triangulation.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mt_extract.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mt_format.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/hausdorff_bound.cpp
)
