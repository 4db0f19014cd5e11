# Tests of the solid module: meshlod_add_test(test_name file.cpp ...)
