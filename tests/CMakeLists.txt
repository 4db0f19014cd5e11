include(GoogleTest)

# Generated meshes shared by the unit tests.
add_library(meshlod_test_support STATIC unit/test_meshes.cpp)
target_include_directories(meshlod_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/unit)
target_compile_definitions(meshlod_test_support PUBLIC MESHLOD_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_link_libraries(meshlod_test_support PUBLIC meshlod::meshlod GTest::gtest meshlod_warnings meshlod_sanitizers)

# meshlod_add_test(NAME source...): one GoogleTest executable, registered with CTest.
function(meshlod_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE meshlod_test_support GTest::gtest_main meshlod_warnings meshlod_sanitizers)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# Each module registers its tests in tests/unit/<module>.cmake.
foreach(module core io metrics simplify geometry terrain multires solid maps)
  include(${CMAKE_CURRENT_SOURCE_DIR}/unit/${module}.cmake)
endforeach()

if(MESHLOD_BUILD_CLI)
  include(${CMAKE_CURRENT_SOURCE_DIR}/integration/cli.cmake)
endif()
