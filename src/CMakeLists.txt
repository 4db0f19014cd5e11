# Each module lists its own sources in sources.cmake (explicit lists, no globbing).
set(MESHLOD_SOURCES)
foreach(module core io metrics simplify geometry terrain multires solid maps)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${module}/sources.cmake)
endforeach()

add_library(meshlod STATIC ${MESHLOD_SOURCES})
add_library(meshlod::meshlod ALIAS meshlod)
target_compile_features(meshlod PUBLIC cxx_std_20)
set_target_properties(meshlod PROPERTIES CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON
                                         CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# No fused multiply-add behind the code's back: with -march flags that enable FMA, GCC would fuse a * b + c in some
# paths and not others, and results (the terrain rasteriser's vector and scalar loops, which must agree bit for bit)
# would depend on the processor the library was built for.
target_compile_options(meshlod PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
target_include_directories(meshlod PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                   PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(meshlod PUBLIC Eigen3::Eigen fmt::fmt Threads::Threads TBB::tbb
                              PRIVATE TinyGLTF::TinyGLTF $<BUILD_INTERFACE:meshlod_warnings>
                                      $<BUILD_INTERFACE:meshlod_sanitizers>)
include(${CMAKE_CURRENT_SOURCE_DIR}/terrain/dependencies.cmake)  # optional GDAL
