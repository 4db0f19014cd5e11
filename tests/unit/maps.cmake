# Tests of the maps module: meshlod_add_test(test_name file.cpp ...)
meshlod_add_test(test_maps
  ${CMAKE_CURRENT_LIST_DIR}/maps/test_polygon_triangulation.cpp
  ${CMAKE_CURRENT_LIST_DIR}/maps/test_dk_hierarchy.cpp
  ${CMAKE_CURRENT_LIST_DIR}/maps/test_orientation.cpp
  ${CMAKE_CURRENT_LIST_DIR}/maps/test_remesh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/maps/test_chart_uvs.cpp
  ${CMAKE_CURRENT_LIST_DIR}/maps/test_verified_remesh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/maps/test_maps_real_data.cpp
)
target_include_directories(test_maps PRIVATE ${CMAKE_CURRENT_LIST_DIR})
