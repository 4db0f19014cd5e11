list(APPEND MESHLOD_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/height_field.cpp
  ${CMAKE_CURRENT_LIST_DIR}/raster_io.cpp
  ${CMAKE_CURRENT_LIST_DIR}/terrain_error.cpp
  ${CMAKE_CURRENT_LIST_DIR}/terrain_sequence.cpp
  ${CMAKE_CURRENT_LIST_DIR}/greedy_insertion.cpp
  ${CMAKE_CURRENT_LIST_DIR}/vertex_removal.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rtin.cpp
  ${CMAKE_CURRENT_LIST_DIR}/border_polyline.cpp
  ${CMAKE_CURRENT_LIST_DIR}/tiled_terrain.cpp
  ${CMAKE_CURRENT_LIST_DIR}/row_error.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pruned_scan.cpp
  ${CMAKE_CURRENT_LIST_DIR}/quantized_mesh.cpp
)
