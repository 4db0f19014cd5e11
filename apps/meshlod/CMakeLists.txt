add_executable(meshlod_cli main.cpp)
set_target_properties(meshlod_cli PROPERTIES OUTPUT_NAME meshlod)
target_link_libraries(meshlod_cli PRIVATE meshlod::meshlod CLI11::CLI11 meshlod_warnings meshlod_sanitizers)
