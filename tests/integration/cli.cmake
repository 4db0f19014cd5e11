# End-to-end tests of the meshlod command line: output, JSON keys and exit codes.
find_package(nlohmann_json REQUIRED)
meshlod_add_test(test_cli ${CMAKE_CURRENT_LIST_DIR}/test_cli.cpp)
target_link_libraries(test_cli PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE MESHLOD_CLI_PATH="$<TARGET_FILE:meshlod_cli>")
add_dependencies(test_cli meshlod_cli)
