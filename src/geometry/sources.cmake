list(APPEND MESHLOD_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/curvature.cpp
  ${CMAKE_CURRENT_LIST_DIR}/laplacian.cpp
  ${CMAKE_CURRENT_LIST_DIR}/normals.cpp
  ${CMAKE_CURRENT_LIST_DIR}/smoothing.cpp
  ${CMAKE_CURRENT_LIST_DIR}/subdivision.cpp
  ${CMAKE_CURRENT_LIST_DIR}/subdivision_polygon.cpp
  ${CMAKE_CURRENT_LIST_DIR}/predicates.cpp
  ${CMAKE_CURRENT_LIST_DIR}/delaunay_2d.cpp
  ${CMAKE_CURRENT_LIST_DIR}/conformal_flattening.cpp
  ${CMAKE_CURRENT_LIST_DIR}/icp.cpp
  ${CMAKE_CURRENT_LIST_DIR}/kd_tree.cpp
  ${CMAKE_CURRENT_LIST_DIR}/parameterization.cpp
  ${CMAKE_CURRENT_LIST_DIR}/parameterization_arap.cpp
  ${CMAKE_CURRENT_LIST_DIR}/parameterization_distortion.cpp
)
