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
  # GDAL is loaded at run time by its soname (gdal_api.cpp says why), so only its headers are used here.
  # The soname: GDAL's own package config states it; CMake's FindGDAL gives the file, whose real name carries it.
  get_target_property(meshlod_gdal_soname GDAL::GDAL IMPORTED_SONAME)
  foreach(config NONE RELEASE RELWITHDEBINFO DEBUG)
    if(NOT meshlod_gdal_soname)
      get_target_property(meshlod_gdal_soname GDAL::GDAL IMPORTED_SONAME_${config})
    endif()
  endforeach()
  if(NOT meshlod_gdal_soname)
    get_target_property(meshlod_gdal_file GDAL::GDAL LOCATION)
    if(meshlod_gdal_file AND EXISTS "${meshlod_gdal_file}")
      file(REAL_PATH "${meshlod_gdal_file}" meshlod_gdal_file)
      get_filename_component(meshlod_gdal_file "${meshlod_gdal_file}" NAME)
      string(REGEX MATCH "^.*\\.so\\.[0-9]+" meshlod_gdal_soname "${meshlod_gdal_file}")
    endif()
  endif()
endif()
if(MESHLOD_HAVE_GDAL AND NOT meshlod_gdal_soname)
  message(WARNING "meshlod: GDAL found but not the soname of its library: terrain will read PNG and ESRI ASCII "
                  "grids only")
  set(MESHLOD_HAVE_GDAL OFF)
endif()
if(MESHLOD_HAVE_GDAL)
  message(STATUS "meshlod: GDAL ${GDAL_VERSION} found (${meshlod_gdal_soname}, loaded on first use): terrain reads "
                 "GeoTIFF and the other GDAL rasters")
  add_library(meshlod_gdal_raster OBJECT ${CMAKE_CURRENT_LIST_DIR}/raster_gdal.cpp ${CMAKE_CURRENT_LIST_DIR}/gdal_api.cpp)
  target_compile_features(meshlod_gdal_raster PRIVATE cxx_std_20)
  set_target_properties(meshlod_gdal_raster PROPERTIES CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON
                                                       CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_include_directories(meshlod_gdal_raster PRIVATE ${PROJECT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}
                             $<TARGET_PROPERTY:GDAL::GDAL,INTERFACE_INCLUDE_DIRECTORIES>)
  target_compile_definitions(meshlod_gdal_raster PRIVATE MESHLOD_GDAL_SONAME="${meshlod_gdal_soname}")
  target_link_libraries(meshlod_gdal_raster PRIVATE Eigen3::Eigen fmt::fmt meshlod_warnings meshlod_sanitizers)
  target_sources(meshlod PRIVATE $<TARGET_OBJECTS:meshlod_gdal_raster>)
  target_link_libraries(meshlod PRIVATE $<LINK_ONLY:${CMAKE_DL_LIBS}>)
  set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/raster_io.cpp PROPERTIES COMPILE_DEFINITIONS MESHLOD_HAVE_GDAL=1)
endif()
set(MESHLOD_HAVE_GDAL ${MESHLOD_HAVE_GDAL} PARENT_SCOPE)
