# Tests of the geometry module: meshlod_add_test(test_name file.cpp ...)
