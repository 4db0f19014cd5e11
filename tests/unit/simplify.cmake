# Tests of the simplify module: meshlod_add_test(test_name file.cpp ...)
