# Tests of the io module: meshlod_add_test(test_name file.cpp ...)
