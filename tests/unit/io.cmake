# Tests of the io module: meshlod_add_test(test_name file.cpp ...)
meshlod_add_test(test_io
  ${CMAKE_CURRENT_LIST_DIR}/io/test_roundtrip.cpp
  ${CMAKE_CURRENT_LIST_DIR}/io/test_formats.cpp
  ${CMAKE_CURRENT_LIST_DIR}/io/test_errors.cpp
  ${CMAKE_CURRENT_LIST_DIR}/io/test_atomic_file.cpp)
