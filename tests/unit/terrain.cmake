# Tests of the terrain module: meshlod_add_test(test_name file.cpp ...)
meshlod_add_test(test_terrain
  ${CMAKE_CURRENT_LIST_DIR}/terrain/test_height_field.cpp
  ${CMAKE_CURRENT_LIST_DIR}/terrain/test_greedy_insertion.cpp
  ${CMAKE_CURRENT_LIST_DIR}/terrain/test_rtin.cpp
  ${CMAKE_CURRENT_LIST_DIR}/terrain/test_tiled_terrain.cpp
  ${CMAKE_CURRENT_LIST_DIR}/terrain/test_terrain_error.cpp
  ${CMAKE_CURRENT_LIST_DIR}/terrain/test_quantized_mesh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/terrain/test_triangle_raster.cpp)
# test_triangle_raster checks the builders' private rasteriser (src/terrain/detail).
target_include_directories(test_terrain PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(test_terrain PRIVATE
  MESHLOD_TERRAIN_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../shared/data/terrain")
if(MESHLOD_HAVE_GDAL)  # GeoTIFF fixtures are generated through GDAL's API
  target_sources(test_terrain PRIVATE ${CMAKE_CURRENT_LIST_DIR}/terrain/test_raster_gdal.cpp)
  target_link_libraries(test_terrain PRIVATE GDAL::GDAL)
endif()
