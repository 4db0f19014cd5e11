list(APPEND MESHLOD_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/connectivity.cpp
  ${CMAKE_CURRENT_LIST_DIR}/error.cpp
  ${CMAKE_CURRENT_LIST_DIR}/generators.cpp
  ${CMAKE_CURRENT_LIST_DIR}/indexed_mesh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mesh_editing.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mesh_measures.cpp
  ${CMAKE_CURRENT_LIST_DIR}/repair.cpp
  ${CMAKE_CURRENT_LIST_DIR}/triangulate.cpp
)
