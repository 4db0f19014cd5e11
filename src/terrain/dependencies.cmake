# Optional dependency of the terrain module, added once the meshlod target exists: GDAL rasters (GeoTIFF and the
# rest). Without libgdal-dev, terrain reads PNG and ESRI ASCII grids only. Only raster_gdal.cpp sees GDAL's
# headers (an object library) and only raster_io.cpp the MESHLOD_HAVE_GDAL switch, so the other sources' flags,
# and everyone's object files, do not depend on whether GDAL is installed.
option(MESHLOD_WITH_GDAL "Read GDAL rasters (GeoTIFF, ...) as height fields" ON)
set(MESHLOD_HAVE_GDAL OFF)
if(MESHLOD_WITH_GDAL)
  find_package(GDAL QUIET GLOBAL)
  if(GDAL_FOUND)
    set(MESHLOD_HAVE_GDAL ON)
  else()
    message(STATUS "meshlod: GDAL not found (Debian: apt-get install libgdal-dev): terrain will read PNG and "
                   "ESRI ASCII grids only, not GeoTIFF")
  endif()
endif()
if(MESHLOD_HAVE_GDAL)
  message(STATUS "meshlod: GDAL ${GDAL_VERSION} found: terrain reads GeoTIFF and the other GDAL rasters")
  add_library(meshlod_gdal_raster OBJECT ${CMAKE_CURRENT_LIST_DIR}/raster_gdal.cpp)
  target_compile_features(meshlod_gdal_raster PRIVATE cxx_std_20)
  set_target_properties(meshlod_gdal_raster PROPERTIES CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON
                                                       CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_include_directories(meshlod_gdal_raster PRIVATE ${PROJECT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(meshlod_gdal_raster PRIVATE GDAL::GDAL Eigen3::Eigen fmt::fmt meshlod_warnings
                                                    meshlod_sanitizers)
  target_sources(meshlod PRIVATE $<TARGET_OBJECTS:meshlod_gdal_raster>)
  target_link_libraries(meshlod PRIVATE $<LINK_ONLY:GDAL::GDAL>)
  set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/raster_io.cpp PROPERTIES COMPILE_DEFINITIONS MESHLOD_HAVE_GDAL=1)
endif()
set(MESHLOD_HAVE_GDAL ${MESHLOD_HAVE_GDAL} PARENT_SCOPE)
