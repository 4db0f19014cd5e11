list(APPEND MESHLOD_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/simplify.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/edge_collapse.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/wedges.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/attribute_quadrics.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/vertex_clustering.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/cell_grid.cpp
  ${CMAKE_CURRENT_LIST_DIR}/out_of_core.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/ply_stream.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/mutable_triangles.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/loop_splitting.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/vertex_removal.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/triangle_collapse.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/pair_contraction.cpp
)
