list(APPEND MESHLOD_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/progressive_mesh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pm_format.cpp
)
