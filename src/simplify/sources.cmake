list(APPEND MESHLOD_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/simplify.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/edge_collapse.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/vertex_clustering.cpp
)
