# Tests of the io module: meshlod_add_test(test_name file.cpp ...)
meshlod_add_test(test_io
  ${CMAKE_CURRENT_LIST_DIR}/io/test_roundtrip.cpp
  ${CMAKE_CURRENT_LIST_DIR}/io/test_formats.cpp
  ${CMAKE_CURRENT_LIST_DIR}/io/test_errors.cpp
  ${CMAKE_CURRENT_LIST_DIR}/io/test_atomic_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/io/test_obj_pieces.cpp
  ${CMAKE_CURRENT_LIST_DIR}/io/test_decimal_parse.cpp
  ${CMAKE_CURRENT_LIST_DIR}/io/test_obj_fast_paths.cpp
  ${CMAKE_CURRENT_LIST_DIR}/io/test_piece_slot.cpp
  ${CMAKE_CURRENT_LIST_DIR}/io/test_file_buffer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/io/test_ply_halves.cpp)
# test_obj_pieces, test_obj_fast_paths, test_piece_slot, test_decimal_parse and test_file_buffer check the readers' private helpers (src/io/detail).
target_include_directories(test_io PRIVATE ${PROJECT_SOURCE_DIR}/src)

# Real-world data (scripts/fetch-data.sh); skipped when the cache is absent. Slow: ctest label `integration`.
add_executable(test_io_data ${CMAKE_CURRENT_LIST_DIR}/io/test_real_data.cpp)
target_link_libraries(test_io_data PRIVATE meshlod_test_support GTest::gtest_main meshlod_warnings meshlod_sanitizers)
gtest_discover_tests(test_io_data DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 900)
