add_executable(meshlod_cli
  main.cpp
  cli_support.cpp
  cmd_compare.cpp
  cmd_convert.cpp
  cmd_generate.cpp
  cmd_info.cpp
  cmd_lod.cpp
  cmd_maps.cpp
  cmd_mt.cpp
  cmd_curvature.cpp
  cmd_param.cpp
  cmd_pm.cpp
  cmd_register.cpp
  cmd_repair.cpp
  cmd_simplify.cpp
  cmd_smooth.cpp
  cmd_solid.cpp
  cmd_subdivide.cpp
  cmd_terrain.cpp)
set_target_properties(meshlod_cli PROPERTIES OUTPUT_NAME meshlod)
find_package(nlohmann_json REQUIRED)
target_link_libraries(meshlod_cli PRIVATE meshlod::meshlod CLI11::CLI11 nlohmann_json::nlohmann_json meshlod_warnings
                                          meshlod_sanitizers)
# Every subcommand includes CLI11, which costs ~10 s of g++ time per including file whatever the optimisation level
# or a precompiled header (it instantiates its validators and option templates in each): compile the subcommands as
# one unity file so that cost is paid once. File-local helpers in cmd_*.cpp need names unique across subcommands.
set_target_properties(meshlod_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
