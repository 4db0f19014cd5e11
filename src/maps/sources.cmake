# Sources of the maps module (MAPS parameterization and remeshing).
list(APPEND MESHLOD_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/orientation.cpp
  ${CMAKE_CURRENT_LIST_DIR}/polygon_triangulation.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/level_mesh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/dk_hierarchy.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/base_charts.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detail/chart_unfolding.cpp
  ${CMAKE_CURRENT_LIST_DIR}/surface_locator.cpp
  ${CMAKE_CURRENT_LIST_DIR}/chart_uvs.cpp
  ${CMAKE_CURRENT_LIST_DIR}/remesh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/verified_remesh.cpp
)
