# Tests of the maps module: meshlod_add_test(test_name file.cpp ...)
