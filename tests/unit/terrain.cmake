# Tests of the terrain module: meshlod_add_test(test_name file.cpp ...)
