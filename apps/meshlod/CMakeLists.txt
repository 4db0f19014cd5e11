add_executable(meshlod_cli
  main.cpp
  cli_support.cpp
  cmd_compare.cpp
  cmd_convert.cpp
  cmd_generate.cpp
  cmd_info.cpp
  cmd_curvature.cpp
  cmd_param.cpp
  cmd_pm.cpp
  cmd_register.cpp
  cmd_repair.cpp
  cmd_simplify.cpp
  cmd_smooth.cpp
  cmd_subdivide.cpp
  cmd_terrain.cpp)
set_target_properties(meshlod_cli PROPERTIES OUTPUT_NAME meshlod)
find_package(nlohmann_json REQUIRED)
target_link_libraries(meshlod_cli PRIVATE meshlod::meshlod CLI11::CLI11 nlohmann_json::nlohmann_json meshlod_warnings
                                          meshlod_sanitizers)
