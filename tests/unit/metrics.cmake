# Tests of the metrics module: meshlod_add_test(test_name file.cpp ...)
