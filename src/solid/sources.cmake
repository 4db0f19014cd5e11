# Sources of the solid module (octree approximation of polyhedral solids).
list(APPEND MESHLOD_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/cell_coverage.cpp
  ${CMAKE_CURRENT_LIST_DIR}/feasible_simplification.cpp
  ${CMAKE_CURRENT_LIST_DIR}/level_surface.cpp
  ${CMAKE_CURRENT_LIST_DIR}/marching_cubes.cpp
  ${CMAKE_CURRENT_LIST_DIR}/planar_reconstruction.cpp
  ${CMAKE_CURRENT_LIST_DIR}/reconstruct_solid.cpp
  ${CMAKE_CURRENT_LIST_DIR}/shell_orientation.cpp
  ${CMAKE_CURRENT_LIST_DIR}/solid_octree.cpp
  ${CMAKE_CURRENT_LIST_DIR}/surface_field.cpp
  ${CMAKE_CURRENT_LIST_DIR}/winding_number.cpp
)
