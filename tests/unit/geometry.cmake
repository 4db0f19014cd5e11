# Tests of the geometry module: meshlod_add_test(test_name file.cpp ...)
meshlod_add_test(test_geometry_2d
  ${CMAKE_CURRENT_LIST_DIR}/geometry/test_predicates.cpp
  ${CMAKE_CURRENT_LIST_DIR}/geometry/test_delaunay_2d.cpp)
meshlod_add_test(test_geometry
  ${CMAKE_CURRENT_LIST_DIR}/geometry/test_normals.cpp
  ${CMAKE_CURRENT_LIST_DIR}/geometry/test_curvature.cpp
  ${CMAKE_CURRENT_LIST_DIR}/geometry/test_smoothing.cpp
  ${CMAKE_CURRENT_LIST_DIR}/geometry/test_subdivision.cpp)
# Cross-checks against CGAL and OpenMesh (subdivision in one file: their headers are slow to compile; smoothing
# against OpenMesh's smoother alone), when both are installed. Not in the sanitizer build: they check results, which
# the release build already does, and cost minutes there.
find_package(OpenMesh CONFIG QUIET)
find_package(CGAL QUIET)
if(TARGET OpenMeshCore AND TARGET CGAL::CGAL AND NOT MESHLOD_SANITIZE)
  target_sources(test_geometry PRIVATE ${CMAKE_CURRENT_LIST_DIR}/geometry/test_subdivision_reference.cpp
                                       ${CMAKE_CURRENT_LIST_DIR}/geometry/test_smoothing_reference.cpp)
  target_link_libraries(test_geometry PRIVATE OpenMeshCore OpenMeshTools CGAL::CGAL)
endif()
meshlod_add_test(test_parameterization ${CMAKE_CURRENT_LIST_DIR}/geometry/test_parameterization.cpp)
meshlod_add_test(test_icp ${CMAKE_CURRENT_LIST_DIR}/geometry/test_icp.cpp)
# Distortion against CGAL's Surface_mesh_parameterization (its ARAP needs Eigen), on the same terms as above.
if(TARGET CGAL::CGAL AND NOT MESHLOD_SANITIZE)
  target_sources(test_parameterization PRIVATE ${CMAKE_CURRENT_LIST_DIR}/geometry/test_parameterization_reference.cpp)
  target_link_libraries(test_parameterization PRIVATE CGAL::CGAL)
  target_compile_definitions(test_parameterization PRIVATE CGAL_EIGEN3_ENABLED)
endif()
meshlod_add_test(test_conformal_flattening ${CMAKE_CURRENT_LIST_DIR}/geometry/test_conformal_flattening.cpp)
