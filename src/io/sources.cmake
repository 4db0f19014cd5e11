list(APPEND MESHLOD_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/detail/common.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/file_buffer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/obj_chunks.cpp
  ${CMAKE_CURRENT_LIST_DIR}/atomic_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mesh_io.cpp
  ${CMAKE_CURRENT_LIST_DIR}/obj.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ply.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/ply_header.cpp
  ${CMAKE_CURRENT_LIST_DIR}/off.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stl.cpp
  ${CMAKE_CURRENT_LIST_DIR}/gltf.cpp
)
